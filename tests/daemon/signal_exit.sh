#!/usr/bin/env bash
# cplslamd exits 0 on SIGINT and on SIGTERM, with the log flushed and closed
# by a stop event. memq:// transport: no network traffic at all.
#   Usage: signal_exit.sh CPLSLAMD WORKDIR
set -euo pipefail
CPLSLAMD="$1"
WORKDIR="$2"
mkdir -p "$WORKDIR"

"$CPLSLAMD" --help | grep -q CPLSLAM_MAP || { echo "FAIL: --help lacks channel names"; exit 1; }
if "$CPLSLAMD" --no-such-flag 2>/dev/null; then echo "FAIL: bad flag accepted"; exit 1; fi

for sig in INT TERM; do
  LOG="$WORKDIR/signal_$sig.jsonl"
  rm -f "$LOG"
  "$CPLSLAMD" --lcm-url memq:// --log "$LOG" --status-period 0.05 2>/dev/null &
  pid=$!
  # Wait until it is up (the start line is written before the threads run).
  for _ in $(seq 100); do
    [ -s "$LOG" ] && break
    sleep 0.05
  done
  sleep 0.2
  kill -"$sig" "$pid"
  rc=0
  wait "$pid" || rc=$?
  if [ "$rc" -ne 0 ]; then echo "FAIL: exit $rc after SIG$sig"; exit 1; fi
  if ! tail -n 1 "$LOG" | grep -q '"event":"stop"'; then
    echo "FAIL: log after SIG$sig does not end with a stop event"; exit 1
  fi
  echo "SIG$sig: exit 0, log closed"
done
