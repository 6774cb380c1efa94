#!/usr/bin/env bash
# Burst test of cplslamd's receive path over real UDP multicast (ttl=0) inside a
# private network namespace created and deleted here (DEVELOPERS.md): the
# stream publisher sends a few thousand measurements back to back (no pacing)
# and resends nothing, so the final map holds every measurement only if every
# first transmission was received. cplslamd runs with its default URL (4 MiB
# socket buffer) and its enlarged LCM receive queue; LCM's default queue of 30
# messages per subscription lost most of such a burst.
#   Usage: multicast_burst.sh CPLSLAMD STREAM_PUBLISHER WORKDIR [POSES]
# Exit 0 pass, 1 fail, 77 skipped (not root, or no `ip netns`).
set -euo pipefail

CPLSLAMD="$1"
PUBLISHER="$2"
WORKDIR="$3"
POSES="${4:-2000}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
# shellcheck source=../../scripts/netns.sh
. "$ROOT/scripts/netns.sh"
NS="cplslam-burst-$$"

netns_available || { echo "SKIP: $NETNS_WHY"; exit 77; }
netns_create "$NS" || { echo "SKIP: $NETNS_WHY"; exit 77; }
daemon_pid=""
cleanup() {
  if [ -n "$daemon_pid" ] && kill -0 "$daemon_pid" 2>/dev/null; then kill -KILL "$daemon_pid" 2>/dev/null || true; fi
  netns_delete "$NS"
}
trap cleanup EXIT

mkdir -p "$WORKDIR"
LOG="$WORKDIR/cplslamd.jsonl"
rm -f "$LOG"
# No --lcm-url: the default URL is under test.
ip netns exec "$NS" env -u LCM_DEFAULT_URL "$CPLSLAMD" --log "$LOG" --status-period 0.2 \
  2>"$WORKDIR/cplslamd.stderr" &
daemon_pid=$!

status=0
ip netns exec "$NS" "$PUBLISHER" --lcm-url "$NETNS_URL" --poses "$POSES" --landmarks 6 --pace-us 0 \
  --wait-final --no-resend --timeout 60 >"$WORKDIR/publisher.out" 2>"$WORKDIR/publisher.stderr" || status=$?
kill -TERM "$daemon_pid"
wait "$daemon_pid" || true
daemon_pid=""
cat "$WORKDIR/publisher.stderr"
if grep -q "recv_buf_size" "$WORKDIR/cplslamd.stderr"; then
  echo "FAIL: cplslamd's default URL drew the missing-recv_buf_size warning:"
  cat "$WORKDIR/cplslamd.stderr"
  exit 1
fi
if [ "$status" -ne 0 ]; then
  echo "FAIL: not every first transmission of the burst reached the map (publisher exit $status)"
  grep '"event":"stop"' "$LOG" || true
  exit 1
fi
updates=$(grep -c '"event":"update"' "$LOG" || true)
echo "PASS: $(cat "$WORKDIR/publisher.out") after $updates coalesced updates, nothing resent"
