#!/usr/bin/env bash
# cplslam-replay as a program: usage errors, file:line errors on bad input,
# simulator output files, a log-only stream through the file:// provider. No network.
set -uo pipefail
REPLAY=$1
DATASETS=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fails=0
passes=0
check() {  # check NAME CONDITION...
  local name=$1
  shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $name"; fails=$((fails + 1)); fi
}

"$REPLAY" --help >"$TMP/help" 2>&1
check "--help exits 0" test $? -eq 0
check "--help lists --lockstep" grep -q -- "--lockstep" "$TMP/help"

"$REPLAY" --no-such-flag >/dev/null 2>"$TMP/err"
check "unknown flag exits 2" test $? -eq 2

printf 'EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 2 1 0 zero 1 0 0 1 0 1\n' >"$TMP/bad.g2o"
"$REPLAY" "$TMP/bad.g2o" --dry-run >/dev/null 2>"$TMP/err"
check "bad file exits 1" test $? -eq 1
check "bad file error names file:line" grep -q "bad.g2o:2:" "$TMP/err"

"$REPLAY" "$TMP/missing.g2o" --dry-run >/dev/null 2>"$TMP/err"
check "missing file exits 1" test $? -eq 1

"$REPLAY" --simulate city --p-loop 7 --output "$TMP/x.g2o" >/dev/null 2>"$TMP/err"
check "bad simulator flag exits 1" test $? -eq 1
check "bad simulator flag explained" grep -q "p_C" "$TMP/err"

"$REPLAY" --simulate tree --n 300 --seed 5 --output "$TMP/t.g2o" 2>/dev/null
check "simulate writes files" test -s "$TMP/t.g2o" -a -s "$TMP/t.tum" -a -s "$TMP/t.landmarks.txt"
check "TUM has one line per pose" test "$(grep -vc '^#' "$TMP/t.tum")" -eq 300
"$REPLAY" "$TMP/t.g2o" --dry-run 2>"$TMP/err"
check "simulated file reads back" grep -q "300 steps" "$TMP/err"
"$REPLAY" "$TMP/t.g2o" --dry-run --steps 120 2>"$TMP/err"
# The first 120 steps are poses 0-119 (the simulator numbers them in order): counted in
# the file, not hard-coded, as the sightings depend on the standard library's distributions.
sightings=$(awk '$1 == "LANDMARK2" && $2 < 120 {n++; seen[$3] = 1} END {print n + 0 " landmark sightings of " length(seen) " landmarks"}' "$TMP/t.g2o")
check "the file has sightings in its first steps" test "${sightings%% *}" -gt 0
check "--steps keeps the first steps" grep -q "t.g2o: 120 steps, 119 odometry, 0 loop closures, $sightings" "$TMP/err"
"$REPLAY" "$TMP/t.g2o" --dry-run --steps 0 >/dev/null 2>"$TMP/err"
check "--steps 0 exits 2" test $? -eq 2
check "--steps 0 explained" grep -q -- "--steps must be at least 1" "$TMP/err"

"$REPLAY" --simulate tree --n 300 --seed 5 --lcm-url none --write-log "$TMP/t.lcmlog" --quiet 2>"$TMP/err"
check "log-only stream exits 0" test $? -eq 0
check "log written" test -s "$TMP/t.lcmlog"

if [ -f "$DATASETS/intel.g2o" ]; then
  "$REPLAY" "$DATASETS/intel.g2o" --lcm-url none --write-log "$TMP/i.lcmlog" --batch 50 --quiet 2>"$TMP/err"
  check "intel log-only batch stream" grep -q "2512 in 35 messages" "$TMP/err"
fi
echo "$passes passed, $fails failed"
test $fails -eq 0
