#!/usr/bin/env bash
# Crash/restart test of cplslamd --journal over real UDP multicast (ttl=0)
# inside a private network namespace created and deleted here (DEVELOPERS.md).
#
# 1. Reference: one uninterrupted run streams the whole synthetic graph; its
#    final map gives the measurement count and F.
# 2. Crash runs: cplslamd with a fresh journal is killed with SIGKILL at
#    random points of the stream (when its journal has grown by a random
#    10-85 % of what it still lacks of the reference journal's size, plus a
#    random 0-20 ms), KILLS times;
#    once, a torn record is appended to the journal before the restart.
#    Every restart reuses the journal; the publisher resends the stream
#    from the start each time (the daemon ignores duplicates).
# 3. A last run finishes the stream; its final map must equal the
#    reference's: same measurement, pose and landmark counts, certified,
#    F equal to 1e-9 relative.
# 4. Injected loss: the publisher skips 20 % of the first transmissions and
#    resends from the daemon's gap reports; the final map must again equal
#    the reference (every measurement exactly once: duplicates are rejected).
# 5. A journal that cannot grow (ulimit -f): cplslamd exits 3 by itself, and a
#    restart on what it wrote recovers at least every measurement of any map
#    it published.
#   Usage: journal_crash_restart.sh CPLSLAMD STREAM_PUBLISHER WORKDIR [KILLS] [SEED]
# Exit 0 pass, 1 fail, 77 skipped (not root, or no `ip netns`).
set -euo pipefail

CPLSLAMD="$1"
PUBLISHER="$2"
WORKDIR="$3"
KILLS="${4:-4}"
SEED="${5:-$(( $(date +%s) % 100000 ))}"
URL='udpm://239.255.76.67:7667?ttl=0'
NS="cplslam-journal-$$"
SKIP=77
RANDOM="$SEED"
echo "seed $SEED (rerun: $0 ... $KILLS $SEED)"

# shellcheck source=../../scripts/netns.sh
. "$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/scripts/netns.sh"
netns_available || { echo "SKIP: $NETNS_WHY"; exit "$SKIP"; }
netns_create "$NS" || { echo "SKIP: $NETNS_WHY"; exit "$SKIP"; }

daemon_pid=""
publisher_pid=""
cleanup() {
  for pid in "$daemon_pid" "$publisher_pid"; do
    if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then kill -KILL "$pid" 2>/dev/null || true; fi
  done
  netns_delete "$NS"
}
trap cleanup EXIT

rm -rf "$WORKDIR"
mkdir -p "$WORKDIR"
POSES=200
LANDMARKS=6
fail() { echo "FAIL: $*"; exit 1; }

start_daemon() {  # journal-dir stderr-file
  ip netns exec "$NS" "$CPLSLAMD" --lcm-url "$URL" --journal "$1" --status-period 0.1 \
    --log "$WORKDIR/cplslamd.jsonl" 2>>"$2" &
  daemon_pid=$!
}
stop_daemon() {  # clean stop, exit 0 expected
  kill -TERM "$daemon_pid"
  local rc=0
  wait "$daemon_pid" || rc=$?
  daemon_pid=""
  [ "$rc" -eq 0 ] || fail "cplslamd exited $rc after SIGTERM"
}
final_run() {  # journal-dir stderr-file [publisher args] -> prints the FINAL line
  # The publisher listens before the daemon starts, so it also sees the map
  # published right after recovery (all it gets if the journal was complete).
  ip netns exec "$NS" "$PUBLISHER" --lcm-url "$URL" --poses "$POSES" --landmarks "$LANDMARKS" \
    --wait-final --timeout 90 "${@:3}" >"$WORKDIR/final.out" 2>>"$2" &
  publisher_pid=$!
  sleep 0.5
  start_daemon "$1" "$2"
  local rc=0
  wait "$publisher_pid" || rc=$?
  publisher_pid=""
  stop_daemon
  [ "$rc" -eq 0 ] || { cat "$2"; fail "publisher exited $rc"; }
  grep '^FINAL ' "$WORKDIR/final.out"
}

# 1. Reference run.
ref=$(final_run "$WORKDIR/ref-journal" "$WORKDIR/ref.stderr")
ref_size=$(stat -c %s "$WORKDIR/ref-journal/measurements.journal")
echo "reference: $ref (journal $ref_size bytes)"

# 2. Crash runs.
J="$WORKDIR/crash-journal"
ERR="$WORKDIR/crash.stderr"
: >"$ERR"
for k in $(seq 1 "$KILLS"); do
  pct=$(( 10 + RANDOM % 76 ))
  extra_ms=$(( RANDOM % 21 ))
  now=$(stat -c %s "$J/measurements.journal" 2>/dev/null || echo 8)
  threshold=$(( now + (ref_size - now) * pct / 100 ))
  # A journal already complete (an earlier kill came after the last record)
  # grows no more: the recovery alone is this run's stretch to kill in. (It
  # may even be above the reference's size by the torn record, which the
  # restart truncates: seed 3310 waited for 69010 bytes of a 69000 journal.)
  [ "$threshold" -le "$ref_size" ] || threshold="$ref_size"
  start_daemon "$J" "$ERR"
  # Kill during the stream, not during start-up: wait for this run's "running"
  # line (printed after the journal is replayed). Otherwise a journal that is
  # already complete gets its SIGKILL before the recovery is even logged.
  for _ in $(seq 1 600); do
    [ "$(grep -c "cplslamd: running" "$ERR" || true)" -ge "$k" ] && break
    sleep 0.05
  done
  ip netns exec "$NS" "$PUBLISHER" --lcm-url "$URL" --poses "$POSES" --landmarks "$LANDMARKS" \
    --timeout 60 2>/dev/null &
  publisher_pid=$!
  size=0
  for _ in $(seq 1 6000); do  # up to 30 s
    size=$(stat -c %s "$J/measurements.journal" 2>/dev/null || echo 0)
    [ "$size" -ge "$threshold" ] && break
    sleep 0.005
  done
  [ "$size" -ge "$threshold" ] || fail "journal did not reach $threshold bytes (at $size)"
  sleep "$(printf '0.%03d' "$extra_ms")"
  kill -KILL "$daemon_pid"
  wait "$daemon_pid" 2>/dev/null || true
  daemon_pid=""
  kill -KILL "$publisher_pid" 2>/dev/null || true
  wait "$publisher_pid" 2>/dev/null || true
  publisher_pid=""
  size=$(stat -c %s "$J/measurements.journal")
  echo "kill $k: SIGKILL at >= $pct % of the rest of the stream (+$extra_ms ms): journal $size bytes"
  if [ "$k" -eq 2 ]; then
    # A torn write: the first 20 bytes of a real record appended.
    dd if="$J/measurements.journal" bs=1 skip=8 count=20 status=none >>"$J/measurements.journal"
    echo "kill $k: appended a torn 20-byte record"
  fi
done

# 3. Finish the stream on the same journal.
got=$(final_run "$J" "$ERR")
echo "after $KILLS crashes: $got"
echo "--- cplslamd stderr of the crash runs"
cat "$ERR"

grep -q "torn tail of 20 bytes truncated" "$ERR" || fail "no torn-tail warning after the torn write"
recoveries=$(grep -c "rebuilt the graph from" "$ERR" || true)
[ "$recoveries" -eq "$KILLS" ] || fail "expected $KILLS recoveries, found $recoveries"
read -r _ rm rp rl rc rf <<<"$ref"
read -r _ gm gp gl gc gf <<<"$got"
[ "$rm" = "$gm" ] || fail "measurements: $gm, uninterrupted $rm"
[ "$rp" = "$gp" ] || fail "poses: $gp, uninterrupted $rp"
[ "$rl" = "$gl" ] || fail "landmarks: $gl, uninterrupted $rl"
[ "$rc" = 1 ] && [ "$gc" = 1 ] || fail "final maps not both certified ($rc, $gc)"
awk -v a="$rf" -v b="$gf" 'BEGIN { d = a - b; if (d < 0) d = -d; s = a < 0 ? -a : a;
  printf "F uninterrupted %.17g, after crashes %.17g, relative difference %.3g\n", a, b, d / s;
  exit !(d <= 1e-9 * s) }' || fail "F differs by more than 1e-9 relative"

# 4. Injected loss: 20 % of the first transmissions skipped, resent from the
#    daemon's gap reports.
lossy=$(final_run "$WORKDIR/lossy-journal" "$WORKDIR/lossy.stderr" --drop 0.2)
grep 'stream_publisher' "$WORKDIR/lossy.stderr"
echo "with 20 % loss and resends: $lossy"
read -r _ lm lp ll lc lf <<<"$lossy"
[ "$lm" = "$rm" ] && [ "$lp" = "$rp" ] && [ "$ll" = "$rl" ] && [ "$lc" = 1 ] \
  || fail "lossy run's map differs in size or certification: $lossy vs $ref"
awk -v a="$rf" -v b="$lf" 'BEGIN { d = a - b; if (d < 0) d = -d; s = a < 0 ? -a : a;
  exit !(d <= 1e-9 * s) }' || fail "lossy run's F differs by more than 1e-9 relative"

# 5. A journal that cannot grow (file size limit, SIGXFSZ ignored: writes fail
#    with EFBIG): cplslamd must stop publishing and exit 3 by itself, and no
#    map may hold more measurements than the journal.
J4="$WORKDIR/full-journal"
ERR4="$WORKDIR/full.stderr"
: >"$ERR4"
# The log goes through a FIFO (not limited by RLIMIT_FSIZE) to a file.
mkfifo "$WORKDIR/full.fifo"
cat "$WORKDIR/full.fifo" >"$WORKDIR/full.jsonl" &
cat_pid=$!
( trap '' XFSZ; ulimit -f 8  # KiB
  exec ip netns exec "$NS" "$CPLSLAMD" --lcm-url "$URL" --journal "$J4" --status-period 0.1 \
    --log - >"$WORKDIR/full.fifo" 2>>"$ERR4" ) &
daemon_pid=$!
ip netns exec "$NS" "$PUBLISHER" --lcm-url "$URL" --poses "$POSES" --landmarks "$LANDMARKS" \
  --timeout 30 2>/dev/null || true
rc=0
for _ in $(seq 1 100); do kill -0 "$daemon_pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$daemon_pid" 2>/dev/null; then fail "cplslamd still running after its journal failed"; fi
wait "$daemon_pid" || rc=$?
daemon_pid=""
wait "$cat_pid" || true
[ "$rc" -eq 3 ] || { cat "$ERR4"; fail "cplslamd exited $rc with an unwritable journal (want 3)"; }
grep -q '"event":"journal_error"' "$WORKDIR/full.jsonl" || fail "no journal_error log event"
max_m=$(grep '"event":"update"' "$WORKDIR/full.jsonl" | grep -v '"map_seq":-1' \
          | sed 's/.*"m":\([0-9]*\).*/\1/' | sort -n | tail -1)
size4=$(stat -c %s "$J4/measurements.journal")
echo "unwritable journal: cplslamd exited 3; journal $size4 bytes; largest map $max_m measurements"
grep 'journal' "$ERR4" | head -3
[ "$size4" -le 8192 ] || fail "journal grew past the limit"
# What it did journal is intact and covers every map it published.
start_daemon "$J4" "$ERR4"
for _ in $(seq 1 100); do grep -q "rebuilt the graph from" "$ERR4" && break; sleep 0.1; done
stop_daemon
journaled=$(sed -n 's/.*rebuilt the graph from \([0-9]*\) journaled.*/\1/p' "$ERR4" | tail -1)
[ -n "$journaled" ] || fail "no recovery from the journal written before the failure"
echo "restart on it: $journaled measurements recovered"
[ -z "$max_m" ] || [ "$max_m" -le "$journaled" ] \
  || fail "a map held $max_m measurements but only $journaled were journaled"
echo "PASS: $KILLS SIGKILLs, $recoveries restarts from the journal, final map equal; 20 % loss recovered from gap reports; unwritable journal -> exit 3"
