#!/usr/bin/env python3
"""Load benchmark (issue 6): each dataset streamed to cplslamd at a robot-like
rate, at 10x and 30x that rate and as fast as possible (no lock-step), inside a private
network namespace (needs root). The daemon coalesces whatever is queued into one
update, so the queue and memory must stay bounded and latency must not explode.

Prints per dataset and rate: measurements/s sustained (stream length over the
time until the last measurement is in a map), updates, end-to-end latency
p50/p99/max per step, the daemon's longest solve, the largest queue depth seen, the daemon's peak RSS,
measurements the replayer resent from gap reports (first transmissions that did
not arrive), datagrams the kernel dropped for a full socket buffer in the
namespace, and whether the final map is certified at the batch optimum.

Usage (the venv's Python, for the lcm module):
  build/venv/bin/python scripts/benchmark_load.py [--rate 10] [--multipliers 1,10,30,max] [--build-dir build] [NAME ...]
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cplslam_logs as logs  # noqa: E402
import lcm_netns  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT = ["intel", "M3500", "victoriaPark"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    ap.add_argument("--datasets", default=os.path.join(os.path.dirname(ROOT), "shared", "datasets", "2D"))
    ap.add_argument("--rate", type=float, default=10.0, help="the robot's pose rate, steps/s (1x)")
    ap.add_argument("--multipliers", default="1,10,30,max",
                    help="rates to run, as multiples of --rate or 'max' (as fast as possible); with "
                         "--rate 100, 30x is just beyond what the daemon solves as it comes, where its "
                         "re-orderings get no idle moment (before max_extended_fill_growth, solves there "
                         "ran away to seconds)")
    ap.add_argument("names", nargs="*", default=DEFAULT)
    args = ap.parse_args()
    pacings = []
    for word in args.multipliers.split(","):
        word = word.strip()
        if word == "max":
            pacings.append(("max", []))
            continue
        try:
            k = float(word)
        except ValueError:
            ap.error(f"--multipliers: '{word}' is neither a number nor 'max'")
        if not k > 0:
            ap.error(f"--multipliers: {word} is not positive")
        pacings.append((f"{k:g}x ({k * args.rate:g}/s)", ["--rate", str(k * args.rate)]))
    print("dataset | rate | measurements | sustained meas/s | updates | p50 ms | p99 ms | max ms | "
          "longest solve ms | max queue | daemon peak MB | resent | kernel UDP drops | final certified | "
          "final F = batch")
    for name in args.names:
        path = os.path.join(args.datasets, name + ".g2o")
        batch = json.loads(subprocess.run([os.path.join(args.build_dir, "core", "cplslam-solve"), "--json", path],
                                          capture_output=True, text=True).stdout)["objective"]
        for label, pacing in pacings:
            with tempfile.TemporaryDirectory() as tmp:
                try:
                    paths = lcm_netns.run_stream(args.build_dir, path, tmp, pacing + ["--drain", "60"])
                except lcm_netns.NetnsUnavailable as e:
                    sys.exit(f"benchmark_load: {e}")
                steps = [json.loads(line) for line in open(paths["latency"]) if line.strip()]
                updates = logs.daemon_updates(paths["log"])
                rss = paths["daemon_peak_rss_mb"]
                drops = paths["udp_rcvbuf_errors"]
                resent = re.search(r"resent\s+(\d+)", paths["replay_output"])
            ms = [1e3 * s["latency_s"] for s in steps if s.get("latency_s") is not None]
            sent = [s for s in steps if s["measurements"] > 0]
            n_meas = sum(s["measurements"] for s in sent)
            # From the first send to the last step's map.
            t_end = max(s["sent_utime"] / 1e6 + (s["latency_s"] or 0) for s in sent)
            t_begin = min(s["sent_utime"] for s in sent) / 1e6
            last = updates[-1]
            print(" | ".join(str(x) for x in [
                name, label, n_meas, f"{n_meas / max(t_end - t_begin, 1e-9):.0f}", len(updates),
                f"{logs.percentile(ms, 0.5):.2f}", f"{logs.percentile(ms, 0.99):.1f}", f"{max(ms):.1f}",
                f"{max(u.get('solve_ms') or 0 for u in updates):.1f}",
                max(u.get("queue_depth", 0) for u in updates), f"{rss:.1f}",
                resent.group(1) if resent else "?", drops,
                "yes" if last["certified"] else "NO",
                "yes" if abs(last["objective"] - batch) <= 1e-6 * batch else f"NO ({last['objective']:.10g})"]),
                flush=True)


if __name__ == "__main__":
    main()
