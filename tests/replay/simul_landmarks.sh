#!/usr/bin/env bash
# A rawlog written by MRPT's own simulator (simul-landmarks, Debian mrpt-apps,
# with the demo config shipped in mrpt-common) loads in cplslam-replay, is
# written as g2o and solves to a certified optimum with every pose and landmark.
#   Usage: simul_landmarks.sh CPLSLAM_REPLAY CPLSLAM_SOLVE
# Exit 0 pass, 1 fail, 77 skipped (simul-landmarks or its config missing).
set -euo pipefail
REPLAY="$1"
SOLVE="$2"
INI=/usr/share/mrpt/config_files/simul-landmarks/simul_landmarks_demo_EKF-SLAM.ini
if ! command -v simul-landmarks >/dev/null 2>&1 || [ ! -r "$INI" ]; then
  echo "SKIP: simul-landmarks (mrpt-apps) or $INI not installed"
  exit 77
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# Same simulation, written to our temp dir and without the 3D window.
sed -e "s|^outDir=.*|outDir=$work/out|" -e 's|^show_in_3d.*|show_in_3d = false|' "$INI" > "$work/sim.ini"
(cd "$work" && simul-landmarks sim.ini > sim.log 2>&1) || { cat "$work/sim.log"; echo "FAIL: simul-landmarks"; exit 1; }
rawlog="$(ls "$work"/out/*.rawlog)"
"$REPLAY" --rawlog "$rawlog" --output "$work/graph.g2o" 2> "$work/replay.log" || {
  cat "$work/replay.log"; echo "FAIL: cplslam-replay could not load $rawlog"; exit 1; }
status=0
"$SOLVE" --json "$work/graph.g2o" > "$work/solve.json" || status=$?
cat "$work/replay.log" "$work/solve.json"
if [ "$status" -ne 0 ]; then echo "FAIL: cplslam-solve exited $status (0 = certified)"; exit 1; fi
# The demo config: 250 steps, 70 landmarks.
grep -q '"n_poses":250,' "$work/solve.json" || { echo "FAIL: expected 250 poses"; exit 1; }
grep -q '"n_landmarks":70,' "$work/solve.json" || { echo "FAIL: expected 70 landmarks"; exit 1; }
echo "PASS: simul-landmarks rawlog loaded and solved, certified"
