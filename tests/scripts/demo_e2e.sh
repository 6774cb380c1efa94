#!/usr/bin/env bash
# The demo end to end on a small simulated Tree (300 poses, 20 trees): scripts/demo.sh
# --no-setup into a temporary folder; checks the three pictures are PNGs, the summary's
# numbers against the daemon log and latency file, and that the final map is certified.
#   Usage: demo_e2e.sh BUILD_DIR WORKDIR
# Exit 0 pass, 1 fail, 77 skipped (not root / no `ip netns`: the demo would leave the
# private namespace; or no venv Python with matplotlib: no pictures).
set -euo pipefail
BUILD_DIR="$1" WORK="$2"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
SKIP=77
# shellcheck source=../../scripts/netns.sh
. "$ROOT/scripts/netns.sh"
netns_available || { echo "SKIP: $NETNS_WHY (the demo would leave the private namespace)"; exit "$SKIP"; }
PY="${CPLSLAM_PYTHON:-$BUILD_DIR/venv/bin/python}"
if ! [ -x "$PY" ] || ! "$PY" -c "import matplotlib" 2>/dev/null; then
  echo "SKIP: no Python with matplotlib at $PY (run scripts/setup_python.sh)"; exit "$SKIP"
fi
rm -rf "$WORK"
mkdir -p "$WORK"
"$BUILD_DIR/replay/cplslam-replay" --simulate tree --n 300 --landmarks 20 --seed 3 --output "$WORK/small.g2o" >/dev/null

out="$WORK/demo"
CPLSLAM_PYTHON="$PY" BUILD_DIR="$BUILD_DIR" bash "$ROOT/scripts/demo.sh" --no-setup --input "$WORK/small.g2o" \
  --output "$out" | tee "$WORK/demo.stdout"
grep -q "private network namespace" "$WORK/demo.stdout" || { echo "FAIL: the demo did not use a private netns"; exit 1; }
grep -q "CERTIFIED" "$WORK/demo.stdout" || { echo "FAIL: the summary does not say CERTIFIED"; exit 1; }

"$PY" - "$ROOT/scripts" "$out" <<'PYEOF'
import json, os, subprocess, sys
scripts, out = sys.argv[1], sys.argv[2]
sys.path.insert(0, scripts)
import cplslam_logs as logs
failures = []
for name in ("map.png", "latency.png", "certification.png"):
    path = os.path.join(out, name)
    if not os.path.isfile(path) or os.path.getsize(path) == 0:
        failures.append(f"{name} missing or empty")
        continue
    with open(path, "rb") as f:
        if f.read(8) != b"\x89PNG\r\n\x1a\n":
            failures.append(f"{name} is not a PNG")
summary = json.loads(subprocess.run(
    [sys.executable, os.path.join(scripts, "demo_summary.py"), "--json", "--log", os.path.join(out, "cplslamd.jsonl"),
     "--latency", os.path.join(out, "latency.jsonl"), "--map", os.path.join(out, "map.g2o")],
    capture_output=True, text=True).stdout)
updates = logs.daemon_updates(os.path.join(out, "cplslamd.jsonl"))
lat = [v for _, v in logs.step_latencies_ms(os.path.join(out, "latency.jsonl"))]
final = logs.read_g2o_estimate(os.path.join(out, "map.g2o"))
expect = {
    "poses": updates[-1]["n_poses"], "landmarks": updates[-1]["n_landmarks"], "maps": len(updates),
    "certified_maps": sum(1 for u in updates if u["certified"]),
    "latency_p50_ms": logs.percentile(lat, 0.5), "latency_p99_ms": logs.percentile(lat, 0.99),
    "final_objective": updates[-1]["objective"], "final_certified": True,
}
for k, v in expect.items():
    if summary.get(k) != v:
        failures.append(f"summary {k} = {summary.get(k)!r}, log says {v!r}")
if expect["poses"] != 300 or len(final.poses) != 300:
    failures.append(f"final map has {len(final.poses)} poses, log {expect['poses']}, expected 300")
if final.info.get("certified") != 1.0 or not updates[-1]["certified"]:
    failures.append("final map not certified")
if abs(final.info.get("objective", -1) - updates[-1]["objective"]) > 1e-9 * max(1.0, updates[-1]["objective"]):
    failures.append("map.g2o objective differs from the log's last update")
for f in failures:
    print("FAIL:", f)
print("demo e2e: " + ("ok" if not failures else f"{len(failures)} failures") +
      f" ({expect['maps']} maps, {expect['poses']} poses, {expect['landmarks']} landmarks)")
sys.exit(1 if failures else 0)
PYEOF
