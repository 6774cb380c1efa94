#!/usr/bin/env python3
"""Pause benchmark (issue 3): a paced stream whose pauses let cplslamd refine, inside a
private network namespace (needs root). Each dataset's first --steps steps go to
cplslamd at --rate steps/s (not lock-step), with cplslamd --refine-idle-ms set so that
a refine, and for an uncertified map its exactness check, starts between most steps and
often overlaps the next measurement. Both give way to it (IncrementalSolver::refine and
check_exactness are asked "is a measurement queued?"); what a measurement still waits
for is in wait_ms.

Prints per dataset, refine-idle period, thread count and run: streamed maps, end-to-end
latency p50/p99/max per step (replayer), the streamed updates' arrival-to-publish p99
(cplslamd's latency_newest_ms: the rest of end-to-end is LCM transport and the replayer)
and wait_ms p99/max (queued until the solver took it), refined maps published, refines
interrupted (and the median ms into them), the uncertified refined maps' exactness
verdicts, and whether the final (refined) map is certified at the batch optimum
(cplslam-solve --first-poses).

Usage (the venv's Python, for the lcm module):
  build/venv/bin/python scripts/benchmark_pauses.py [--rate 20] [--steps 1000]
      [--refine-idle-ms 30[,20,...]] [--threads 2[,1]] [--runs 2] [--exactness-check on|off]
      [--build-dir build] [NAME ...]
"""
import argparse
import collections
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cplslam_logs as logs  # noqa: E402
import lcm_netns  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# M3500c's maps of 599-1911 poses are not certified (the relaxation is not exact there):
# its first 1000 steps give refines of uncertified maps, and their checks, at every pause.
DEFAULT = ["M3500c"]


def summarize(paths):
    """The row's figures from one run's replayer latency file and daemon log."""
    records = logs.read_jsonl(paths["log"])
    updates = [r for r in records if r.get("event") == "update" and r.get("map_seq", -1) >= 0]
    streamed = [u for u in updates if u.get("measurements", 0) > 0]
    refined = [u for u in updates if u.get("measurements", 0) == 0 and u.get("refined")]
    waits = [u["wait_ms"] for u in streamed if u.get("wait_ms") is not None]
    inside = [u["latency_newest_ms"] for u in streamed if u.get("latency_newest_ms") is not None]
    latency = [v for _, v in logs.step_latencies_ms(paths["latency"])]
    interrupted = []
    for r in records:
        if r.get("event") == "refine_interrupted":
            m = re.search(r"after ([0-9.]+) ms", r.get("message", ""))
            interrupted.append(float(m.group(1)) if m else float("nan"))
    verdicts = collections.Counter(u.get("exactness", "-") for u in refined if not u["certified"])
    return {"streamed": len(streamed), "latency": latency, "waits": waits, "inside": inside, "refined": len(refined),
            "interrupted": interrupted, "verdicts": verdicts, "last": updates[-1]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    ap.add_argument("--datasets", default=os.path.join(os.path.dirname(ROOT), "shared", "datasets", "2D"))
    ap.add_argument("--rate", type=float, default=20.0, help="steps/s")
    ap.add_argument("--steps", type=int, default=1000, help="the dataset's first N steps (poses)")
    ap.add_argument("--refine-idle-ms", default="30",
                    help="cplslamd's --refine-idle-ms, comma-separated to compare (at 20 steps/s, 30 ms "
                         "starts a refine that often runs into the next step)")
    ap.add_argument("--exactness-check", default="on", choices=["on", "off"])
    ap.add_argument("--threads", default="2",
                    help="cplslamd's --threads, comma-separated to compare (runs interleaved)")
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("names", nargs="*", default=DEFAULT)
    args = ap.parse_args()
    if not args.rate > 0 or args.steps < 1 or args.runs < 1:
        ap.error("--rate must be > 0, --steps and --runs at least 1")
    try:
        idles = [int(w) for w in args.refine_idle_ms.split(",")]
    except ValueError:
        ap.error(f"--refine-idle-ms: '{args.refine_idle_ms}' is not a comma-separated list of integers")
    threads = args.threads.split(",")
    if any(t not in ("1", "2") for t in threads):
        ap.error(f"--threads: '{args.threads}' is not a comma-separated list of 1 and 2")
    print("dataset | refine idle ms | threads | run | streamed maps | p50 ms | p99 ms | max ms | arrival-to-publish p99 ms | wait p99 ms | "
          "wait max ms | refined maps | refines interrupted (median ms into them) | uncertified refined: "
          "exactness | final certified | final F = batch")
    for name in args.names:
        path = os.path.join(args.datasets, name + ".g2o")
        solve = subprocess.run([os.path.join(args.build_dir, "core", "cplslam-solve"), "--json", path,
                                "--first-poses", str(args.steps)], capture_output=True, text=True)
        try:
            batch = json.loads(solve.stdout)["objective"]
        except (json.JSONDecodeError, KeyError):
            sys.exit(f"benchmark_pauses: cplslam-solve failed on {path}: {solve.stderr.strip()}")
        for idle in idles:
            for run, thread_count in ((r, t) for r in range(1, args.runs + 1) for t in threads):
                with tempfile.TemporaryDirectory() as tmp:
                    try:
                        paths = lcm_netns.run_stream(
                            args.build_dir, path, tmp,
                            ["--rate", str(args.rate), "--steps", str(args.steps), "--wait-refined", "--drain", "60"],
                            record_map=False,
                            daemon_args=["--refine-idle-ms", str(idle), "--exactness-check", args.exactness_check,
                                         "--threads", thread_count])
                    except lcm_netns.NetnsUnavailable as e:
                        sys.exit(f"benchmark_pauses: {e}")
                    s = summarize(paths)
                last, ms, waits, stops = s["last"], s["latency"], s["waits"], s["interrupted"]
                verdicts = ", ".join(f"{k} {v}" for k, v in sorted(s["verdicts"].items())) or "-"
                print(" | ".join(str(x) for x in [
                    name, idle, thread_count, run, s["streamed"], f"{logs.percentile(ms, 0.5):.2f}",
                    f"{logs.percentile(ms, 0.99):.1f}", f"{max(ms):.1f}", f"{logs.percentile(s['inside'], 0.99):.1f}", f"{logs.percentile(waits, 0.99):.1f}",
                    f"{max(waits):.1f}", s["refined"],
                    f"{len(stops)} ({statistics.median(stops):.1f})" if stops else "0",
                    verdicts, "yes" if last["certified"] else "NO",
                    "yes" if abs(last["objective"] - batch) <= 1e-6 * batch else f"NO ({last['objective']:.10g})"]),
                    flush=True)


if __name__ == "__main__":
    main()
