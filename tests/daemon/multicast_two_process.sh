#!/usr/bin/env bash
# Two-process test of cplslamd over real UDP multicast, inside a private
# network namespace created and deleted here (see DEVELOPERS.md): loopback
# only, multicast route on lo, ttl=0. Nothing leaves the namespace.
#   Usage: multicast_two_process.sh CPLSLAMD TEST_PUBLISHER WORKDIR
# Exit 0 pass, 1 fail, 77 skipped (not root, or no `ip netns`).
set -euo pipefail

CPLSLAMD="$1"
PUBLISHER="$2"
WORKDIR="$3"
URL='udpm://239.255.76.67:7667?ttl=0'
NS="cplslam-test-$$"
SKIP=77
# shellcheck source=../../scripts/netns.sh
. "$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/scripts/netns.sh"

netns_available || { echo "SKIP: $NETNS_WHY"; exit "$SKIP"; }
netns_create "$NS" || { echo "SKIP: $NETNS_WHY"; exit "$SKIP"; }

daemon_pid=""
cleanup() {
  if [ -n "$daemon_pid" ] && kill -0 "$daemon_pid" 2>/dev/null; then
    kill -KILL "$daemon_pid" 2>/dev/null || true
  fi
  netns_delete "$NS"
}
trap cleanup EXIT

mkdir -p "$WORKDIR"
LOG="$WORKDIR/cplslamd.jsonl"
rm -f "$LOG"

ip netns exec "$NS" "$CPLSLAMD" --lcm-url "$URL" --log "$LOG" --status-period 0.2 \
  2>"$WORKDIR/cplslamd.stderr" &
daemon_pid=$!

status=0
ip netns exec "$NS" "$PUBLISHER" --lcm-url "$URL" --poses 60 --landmarks 4 --timeout 60 \
  || status=$?

# Clean shutdown on SIGTERM: exit 0, log flushed and closed with a stop event.
kill -TERM "$daemon_pid"
daemon_status=0
wait "$daemon_pid" || daemon_status=$?
daemon_pid=""

echo "--- cplslamd stderr"
cat "$WORKDIR/cplslamd.stderr"
if [ "$status" -ne 0 ]; then
  echo "FAIL: test publisher exited $status"
  exit 1
fi
if [ "$daemon_status" -ne 0 ]; then
  echo "FAIL: cplslamd exited $daemon_status after SIGTERM"
  exit 1
fi
if ! tail -n 1 "$LOG" | grep -q '"event":"stop"'; then
  echo "FAIL: log does not end with a stop event"
  exit 1
fi
rejected=$(grep -c '"event":"rejected"' "$LOG" || true)
updates=$(grep -c '"event":"update"' "$LOG" || true)
if [ "$rejected" -ne 5 ]; then
  echo "FAIL: expected 5 rejection lines in the log, found $rejected"
  exit 1
fi
echo "PASS: $updates update lines, $rejected rejections logged, cplslamd exited 0"
