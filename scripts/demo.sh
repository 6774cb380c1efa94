#!/usr/bin/env bash
# The main job: set up (packages + build), then run cplslamd and cplslam-replay
# as two processes over LCM on the built-in simulated Tree dataset, in
# lock-step, and summarize. Output folder: demo-output/ (or --output DIR).
#
#   Usage: scripts/demo.sh [--input FILE.g2o] [--output DIR] [--no-setup]
#
# As root, the two processes run inside a private network namespace created and
# deleted here (loopback only, multicast route on lo, ttl=0; see DEVELOPERS.md).
# Otherwise they use udpm with ttl=0, which keeps the traffic on this host.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=netns.sh
. "$ROOT/scripts/netns.sh"
INPUT="$ROOT/replay/data/tree_demo.g2o"
OUT="$ROOT/demo-output"
SETUP=1
while [ $# -gt 0 ]; do
  case "$1" in
    --input) INPUT="$2"; shift 2 ;;
    --output) OUT="$2"; shift 2 ;;
    --no-setup) SETUP=0; shift ;;
    -h|--help) sed -n 2,11p "$0"; exit 0 ;;
    *) echo "demo: unknown option $1" >&2; exit 2 ;;
  esac
done
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
if [ "$SETUP" = 1 ]; then
  BUILD_DIR="$BUILD_DIR" bash "$ROOT/scripts/setup.sh"
fi
DAEMON="$BUILD_DIR/daemon/cplslamd"
REPLAY="$BUILD_DIR/replay/cplslam-replay"
for bin in "$DAEMON" "$REPLAY"; do
  [ -x "$bin" ] || { echo "demo: $bin not built (run scripts/setup.sh)" >&2; exit 1; }
done
[ -r "$INPUT" ] || { echo "demo: cannot read $INPUT" >&2; exit 1; }

mkdir -p "$OUT"
rm -f "$OUT/cplslamd.jsonl" "$OUT/latency.jsonl" "$OUT/map.lcmlog" "$OUT/recorder.out"
# ttl=0: never leaves the host; a 4 MiB receive buffer, since LCM over UDP
# silently drops a message larger than the socket buffer (big maps).
URL='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'
RUN=()
NS=""
daemon_pid=""
recorder_pid=""
cleanup() {
  for pid in $daemon_pid $recorder_pid; do
    if kill -0 "$pid" 2>/dev/null; then kill -KILL "$pid" 2>/dev/null || true; fi
  done
  netns_delete "$NS"
}
trap cleanup EXIT
if netns_available && netns_create "cplslam-demo-$$"; then
  NS="cplslam-demo-$$"
  RUN=(ip netns exec "$NS")
  echo "demo: private network namespace $NS, $URL"
else
  # A namespace that was created but could not get loopback multicast is an error.
  case "$NETNS_WHY" in "cannot set up"*) echo "demo: $NETNS_WHY" >&2; exit 1 ;; esac
  echo "demo: $URL (ttl=0: this host only)"
fi

# The venv's Python (scripts/setup_python.sh) records the last certified_map_t
# message itself, decoded later with the lcm-gen Python types for map.png.
PY="${CPLSLAM_PYTHON:-$BUILD_DIR/venv/bin/python}"
HAVE_PY=0
if [ -x "$PY" ] && "$PY" -c "import lcm, matplotlib" 2>/dev/null; then HAVE_PY=1; fi
if [ "$HAVE_PY" = 1 ]; then
  "${RUN[@]}" "$PY" "$ROOT/scripts/record_last_map.py" --lcm-url "$URL" --output "$OUT/map.lcmlog" \
    >"$OUT/recorder.out" 2>"$OUT/recorder.stderr" &
  recorder_pid=$!  # ip netns exec execs the command: this is the recorder itself
  ready=""
  for _ in $(seq 300); do
    if grep -q '^ready' "$OUT/recorder.out" 2>/dev/null; then ready=ready; break; fi
    sleep 0.1
  done
  [ "${ready:-}" = ready ] || { echo "demo: map recorder did not start, see $OUT/recorder.stderr" >&2; exit 1; }
fi

"${RUN[@]}" "$DAEMON" --lcm-url "$URL" --log "$OUT/cplslamd.jsonl" --status-period 0.5 \
  2>"$OUT/cplslamd.stderr" &
daemon_pid=$!
sleep 0.5  # let the daemon open its socket

echo "demo: streaming $(basename "$INPUT") in lock-step, one measurement_batch_t per step"
# --wait-refined: after the last step the replayer also waits for the map
# cplslamd refines once the stream pauses (--refine-idle-ms), so map.g2o is
# the refined map, at the batch solver's accuracy, not the last streamed one.
"${RUN[@]}" "$REPLAY" "$INPUT" --lcm-url "$URL" --lockstep --batch 1 --timeout 30 --wait-refined \
  --latency "$OUT/latency.jsonl" --final-map "$OUT/map.g2o"

kill -INT "$daemon_pid"
wait "$daemon_pid" || { echo "demo: cplslamd exited with an error, see $OUT/cplslamd.stderr" >&2; exit 1; }
daemon_pid=""
if [ -n "$recorder_pid" ]; then
  sleep 0.2  # the daemon's last map is in flight
  kill -INT "$recorder_pid"
  wait "$recorder_pid" || echo "demo: the map recorder saw no map, see $OUT/recorder.stderr" >&2
  recorder_pid=""
fi

python3 "$ROOT/scripts/demo_summary.py" --log "$OUT/cplslamd.jsonl" --latency "$OUT/latency.jsonl" \
  --map "$OUT/map.g2o" --tum "$OUT/map.tum"
echo "demo: results in $OUT (map.g2o, map.tum, cplslamd.jsonl, latency.jsonl)"

# Pictures (scripts/plot_*.py) with the venv's Python; ground truth drawn when
# INPUT.tum (and INPUT.landmarks.txt) lie beside the input.
if [ "$HAVE_PY" = 1 ]; then
  TRUTH=()
  if [ -r "${INPUT%.g2o}.tum" ]; then
    TRUTH+=(--ground-truth "${INPUT%.g2o}.tum")
    if [ -r "${INPUT%.g2o}.landmarks.txt" ]; then TRUTH+=(--ground-truth-landmarks "${INPUT%.g2o}.landmarks.txt"); fi
  fi
  MAP=(--map "$OUT/map.g2o")
  if [ -s "$OUT/map.lcmlog" ]; then MAP=(--map-log "$OUT/map.lcmlog" --lcmtypes "$BUILD_DIR/lcmtypes/python"); fi
  "$PY" "$ROOT/scripts/plot_map.py" "${MAP[@]}" "${TRUTH[@]}" --output "$OUT/map.png"
  "$PY" "$ROOT/scripts/plot_latency.py" --log "$OUT/cplslamd.jsonl" --latency "$OUT/latency.jsonl" \
    --output "$OUT/latency.png"
  "$PY" "$ROOT/scripts/plot_certification.py" --log "$OUT/cplslamd.jsonl" --output "$OUT/certification.png"
  echo "demo: pictures in $OUT (map.png from the certified_map_t message, latency.png, certification.png)"
else
  echo "demo: pictures skipped: no Python with lcm and matplotlib at $PY (run scripts/setup_python.sh)"
fi
