#!/usr/bin/env bash
# End to end over UDP multicast: cplslamd and cplslam-replay in two processes
# inside a private network namespace made here (DEVELOPERS.md), lock-step on each
# dataset; the final map must be certified, every step must have been answered by
# a map (no lock-step timeout), and the map must equal the batch optimum of
# cplslam-solve (same objective, same poses after a rigid alignment). The
# replayer waits for the refined map (--wait-refined: cplslamd refines once the
# stream pauses), so the objective must match to 1e-8 relative.
#
# usage: e2e_netns.sh REPLAY DAEMON SOLVE DATASET...
# Environment: REPLAY_ARGS / DAEMON_ARGS, extra arguments (word-split), e.g. a
# lossy stream: REPLAY_ARGS="--batch 1 --drop 0.05" DAEMON_ARGS="--status-period 0.2"
# (the replayer resends what the daemon's gap reports say is missing).
# Exit 77 (skipped) when not root or without iproute2 / python3.
set -euo pipefail

if [ $# -lt 4 ]; then
  echo "usage: $0 REPLAY DAEMON SOLVE DATASET..." >&2
  exit 2
fi
REPLAY=$1 DAEMON=$2 SOLVE=$3
shift 3
# The shared benchmarks live outside the project: without their folder, skip.
for DATASET in "$@"; do
  if [ ! -d "$(dirname "$DATASET")" ]; then
    echo "skipped: dataset folder $(dirname "$DATASET") not found"
    exit 77
  fi
done
# shellcheck source=../../scripts/netns.sh
. "$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/scripts/netns.sh"
if ! netns_available || ! command -v python3 >/dev/null; then
  echo "skipped: needs root, iproute2 and python3 for a private network namespace"
  exit 77
fi

NS=cplslam_replay_e2e_$$
TMP=$(mktemp -d)
DPID=
cleanup() {
  if [ -n "$DPID" ] && kill -0 "$DPID" 2>/dev/null; then
    kill -INT "$DPID" 2>/dev/null || true
    wait "$DPID" 2>/dev/null || true
  fi
  netns_delete "$NS"
  rm -rf "$TMP"
}
trap cleanup EXIT

netns_create "$NS" || { echo "FAIL: $NETNS_WHY"; exit 1; }
URL="$NETNS_URL"

status=0
for DATASET in "$@"; do
  name=$(basename "$DATASET")
  echo "== $name"
  # shellcheck disable=SC2086  # extra arguments are meant to be word-split
  ip netns exec "$NS" "$DAEMON" --lcm-url "$URL" ${DAEMON_ARGS:---status-period 0} >"$TMP/daemon.out" 2>&1 &
  DPID=$!
  sleep 1
  set +e
  # shellcheck disable=SC2086
  ip netns exec "$NS" "$REPLAY" "$DATASET" --lcm-url "$URL" --lockstep --timeout 60 --quiet \
    --wait-refined --final-map "$TMP/map.g2o" --latency "$TMP/latency.jsonl" ${REPLAY_ARGS:-} 2>"$TMP/replay.err"
  rc=$?
  set -e
  kill -INT "$DPID"
  wait "$DPID" || true
  DPID=
  cat "$TMP/replay.err"
  tail -n 1 "$TMP/daemon.out"
  if [ $rc -ne 0 ]; then
    echo "FAIL $name: cplslam-replay exited $rc"
    status=1
    continue
  fi
  case " ${REPLAY_ARGS:-} " in
    *" --drop "*)  # the loss must have happened and been repaired by resending
      read -r resent dropped < <(sed -n 's/^ *resent *\([0-9]*\) .*dropped on purpose \([0-9]*\).*/\1 \2/p' "$TMP/replay.err")
      if [ -z "${dropped:-}" ] || [ "$dropped" -eq 0 ] || [ "$resent" -lt "$dropped" ]; then
        echo "FAIL $name: expected resends to cover the dropped messages (resent ${resent:-?}, dropped ${dropped:-?})"
        status=1
        continue
      fi ;;
  esac
  set +e
  "$SOLVE" "$DATASET" --json --output "$TMP/batch.g2o" >"$TMP/batch.json"
  src=$?
  set -e
  if [ $src -ne 0 ]; then
    echo "FAIL $name: batch cplslam-solve exited $src"
    status=1
    continue
  fi
  if ! python3 - "$TMP/map.g2o" "$TMP/batch.g2o" "$TMP/batch.json" "$TMP/latency.jsonl" "$name" <<'PY'
import json, math, sys
map_path, batch_path, batch_json, latency_path, name = sys.argv[1:6]

def read(path):
    poses, lms, meta = {}, {}, {}
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == '#':
            for kv in t[1:]:
                if '=' in kv:
                    k, v = kv.split('=', 1)
                    meta[k] = v
        elif t[0] == 'VERTEX_SE2':
            poses[int(t[1])] = (float(t[2]), float(t[3]), float(t[4]))
        elif t[0] == 'VERTEX_XY':
            lms[int(t[1])] = (float(t[2]), float(t[3]))
    return poses, lms, meta

mp, ml, meta = read(map_path)
bp, bl, _ = read(batch_path)
batch = json.load(open(batch_json))
ok = True
def fail(msg):
    global ok
    ok = False
    print("FAIL %s: %s" % (name, msg))

if meta.get('certified') != '1':
    fail('final map not certified')
if set(mp) != set(bp) or set(ml) != set(bl):
    fail('different poses/landmarks: map %d+%d, batch %d+%d' % (len(mp), len(ml), len(bp), len(bl)))
steps = [json.loads(l) for l in open(latency_path)]
missing = [s['step'] for s in steps if s['measurements'] > 0 and s['latency_s'] is None]
timeouts = [s['step'] for s in steps if s['lockstep_timeout']]
if missing or timeouts:
    fail('%d steps without a map, %d lock-step timeouts' % (len(missing), len(timeouts)))
f_map, f_batch = float(meta['objective']), float(batch['objective'])
rel = abs(f_map - f_batch) / max(abs(f_batch), 1e-300)
if meta.get('refined') != '1':
    fail('final map not refined (--wait-refined)')
if rel > 1e-8:
    fail('objective %.12g vs batch %.12g (rel %.2e)' % (f_map, f_batch, rel))
# Rigid alignment (2-D Procrustes) of the map's positions onto the batch's.
ids = sorted(set(mp) & set(bp))
pts = [(mp[i][0], mp[i][1], bp[i][0], bp[i][1]) for i in ids] + \
      [(ml[i][0], ml[i][1], bl[i][0], bl[i][1]) for i in sorted(set(ml) & set(bl))]
n = len(pts)
ax = sum(p[0] for p in pts) / n; ay = sum(p[1] for p in pts) / n
bx = sum(p[2] for p in pts) / n; by = sum(p[3] for p in pts) / n
s_dot = sum((p[0]-ax)*(p[2]-bx) + (p[1]-ay)*(p[3]-by) for p in pts)
s_crs = sum((p[0]-ax)*(p[3]-by) - (p[1]-ay)*(p[2]-bx) for p in pts)
th = math.atan2(s_crs, s_dot); c, s = math.cos(th), math.sin(th)
err = 0.0
for p in pts:
    x = c*(p[0]-ax) - s*(p[1]-ay) + bx
    y = s*(p[0]-ax) + c*(p[1]-ay) + by
    err = max(err, math.hypot(x - p[2], y - p[3]))
scale = max(math.hypot(p[2]-bx, p[3]-by) for p in pts)
if err > 1e-4 * max(1.0, scale):
    fail('positions differ from the batch optimum by up to %.3e m after alignment' % err)
print('%s %s: %d steps, final map certified, objective %.12g (batch %.12g, rel %.1e), max aligned position difference %.2e m'
      % ('OK' if ok else 'FAIL', name, len(steps), f_map, f_batch, rel, err))
sys.exit(0 if ok else 1)
PY
  then
    status=1
  fi
done
exit $status
