#!/usr/bin/env python3
"""Batch benchmark: cplslam-solve on every shared planar dataset.

Prints one row per dataset: sizes, objective F, certification, rank, the
solver's own time split, whole-process wall time (parse included) and peak
RSS, each the median over --runs runs, next to the reference CPL-SLAM
solve+certify times from the core issue (target: at most half of them).

Usage: scripts/benchmark_batch.py [--solver build/core/cplslam-solve]
                                  [--datasets ../shared/datasets/2D] [--runs 5]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# Reference CPL-SLAM solve + certification seconds and peak MB (core issue).
REFERENCE_S = {"CSAIL": 0.105, "intel": 0.078, "M3500": 0.317, "M3500c": 0.414,
               "city10000": 1.11, "ais2klinik": 4.97, "kitti_02": 5.67, "kitti_08": 7.55,
               "cityTrees10000": 0.629, "victoriaPark": 0.753}
REFERENCE_MB = {"city10000": 54, "victoriaPark": 42}


def run_measured(solver, path):
    t0 = time.perf_counter()
    proc = subprocess.Popen([str(solver), "--json", str(path)], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL)
    out = proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode not in (0, 1):
        raise RuntimeError(f"{path}: cplslam-solve exited {proc.returncode}")
    return wall, usage.ru_maxrss / 1024.0, json.loads(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--solver", default=str(ROOT / "build/core/cplslam-solve"))
    ap.add_argument("--datasets", default=str(ROOT.parent / "shared/datasets/2D"))
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    args = ap.parse_args()
    files = sorted(Path(args.datasets).glob("*.g2o"))
    if not files:
        sys.exit(f"no .g2o files in {args.datasets}")
    cols = ["dataset", "n", "n'", "F", "cert", "rank", "optimize s", "certify s", "solver total s",
            "wall s", "peak MB", "ref s", "wall/ref"]
    rows = []
    for f in files:
        walls, rss, last = [], [], None
        for _ in range(args.runs):
            w, m, d = run_measured(args.solver, f)
            walls.append(w)
            rss.append(m)
            last = d
        wall = statistics.median(walls)
        ref = REFERENCE_S.get(f.stem)
        t = last["times"]
        rows.append([f.stem, last["n_poses"], last["n_landmarks"], f"{last['objective']:.10g}",
                     "yes" if last["certified"] else "NO", last["rank"], f"{t['optimize']:.3f}",
                     f"{t['certify']:.3f}", f"{t['total']:.3f}", f"{wall:.3f}", f"{max(rss):.1f}",
                     f"{ref:.3f}" if ref else "", f"{wall / ref:.2f}" if ref else ""])
    if args.markdown:
        print("| " + " | ".join(cols) + " |")
        print("|" + "---|" * len(cols))
        for r in rows:
            print("| " + " | ".join(str(x) for x in r) + " |")
    else:
        widths = [max(len(str(c)), *(len(str(r[i])) for r in rows)) for i, c in enumerate(cols)]
        print("  ".join(str(c).rjust(w) for c, w in zip(cols, widths)))
        for r in rows:
            print("  ".join(str(x).rjust(w) for x, w in zip(r, widths)))
    print(f"(median of {args.runs} runs; wall = whole process incl. parse; "
          f"reference = CPL-SLAM solve+certify; target wall/ref <= 0.5; "
          f"reference peak MB: city10000 {REFERENCE_MB['city10000']}, victoriaPark {REFERENCE_MB['victoriaPark']})")


if __name__ == "__main__":
    main()
