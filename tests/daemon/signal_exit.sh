#!/usr/bin/env bash
# cplslamd exits 0 on SIGINT and on SIGTERM, with the log flushed and closed
# by a stop event. memq:// transport: no network traffic at all.
#   Usage: signal_exit.sh CPLSLAMD WORKDIR
set -euo pipefail
CPLSLAMD="$1"
WORKDIR="$2"
mkdir -p "$WORKDIR"

# (Into a file: grep -q stops reading at the match, and a help text over the
# 4 KiB stdout buffer then dies of SIGPIPE, which pipefail reports.)
"$CPLSLAMD" --help > "$WORKDIR/help.txt"
grep -q CPLSLAM_MAP "$WORKDIR/help.txt" || { echo "FAIL: --help lacks channel names"; exit 1; }
expect_exit() {  # expected-code message-substring args...
  local want="$1" text="$2"; shift 2
  local rc=0 err
  err="$("$CPLSLAMD" "$@" 2>&1 >/dev/null)" || rc=$?
  if [ "$rc" -ne "$want" ] || [[ "$err" != *"$text"* ]]; then
    echo "FAIL: cplslamd $* exited $rc with '$err' (want $want and '$text')"; exit 1
  fi
}
expect_exit 2 "unknown option '--no-such-flag'" --no-such-flag
expect_exit 2 "--status-period: expected a number" --status-period soon
expect_exit 1 "cannot open log file '/nonexistent-dir/x.jsonl'" --lcm-url memq:// --log /nonexistent-dir/x.jsonl
expect_exit 1 "cannot initialise LCM" --lcm-url nosuchprovider://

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
