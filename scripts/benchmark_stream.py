#!/usr/bin/env python3
"""Streaming benchmark (issue 3): each dataset through cplslamd in lock-step over
LCM (cplslam-replay sends step k as one measurement_batch_t and waits for the map
that includes it), inside a private network namespace (needs root).

Prints per dataset: end-to-end latency p50/p90/p99/max per step (each the median
over --runs runs), the share of maps certified (the lowest of the runs), the final F
(the last map: refined at shutdown) against the batch optimum (cplslam-solve), next
to the iSAM2 anchor measured on this machine (GTSAM 4.3, lock-step, from issue 3)
and, with --isam2, iSAM2 measured again in this run, interleaved with ours, and the
ratios of our p50 and p99 to its (the machine's speed drifts by tens of percent
between runs, up to 2x between hours: compare within one run).

Usage (with the venv's Python, for the lcm module):
  build/venv/bin/python scripts/benchmark_stream.py [--build-dir build]
      [--datasets ../shared/datasets/2D] [--runs 3] [--isam2] [NAME ...]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cplslam_logs as logs  # noqa: E402
import lcm_netns  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# iSAM2 on this machine (issue 3): p50, p99 [ms] and final F.
ISAM2 = {"CSAIL": (0.124, 2.35, 31.7669), "FR079": (0.138, 1.42, 28.5871), "MITb": (0.091, 1.86, 61.1543),
         "intel": (0.425, 2.64, 52.3674), "M3500": (0.986, 12.35, 193.899), "M3500c": (1.386, 47.83, 4575.10),
         "manhattan": (1.097, 33.99, 6432.48), "kitti_00": (1.150, 26.76, 125.694),
         "kitti_06": (0.154, 9.82, 35.4497), "victoriaPark": (2.787, 216.4, 467.503)}
DEFAULT = ["CSAIL", "FR079", "MITb", "intel", "kitti_06", "M3500", "victoriaPark"]


def batch_objective(build_dir, path):
    out = subprocess.run([os.path.join(build_dir, "core", "cplslam-solve"), "--json", path],
                         capture_output=True, text=True)
    return json.loads(out.stdout)["objective"]


def run_ours(build_dir, path):
    """One lock-step run: (per-step latencies ms, daemon update lines)."""
    with tempfile.TemporaryDirectory() as tmp:
        try:
            # No map recorder: the replayer is the map's only listener, as iSAM2 runs alone.
            paths = lcm_netns.run_lockstep(build_dir, path, tmp, timeout_s=60, record_map=False)
        except lcm_netns.NetnsUnavailable as e:
            sys.exit(f"benchmark_stream: {e}")
        return [v for _, v in logs.step_latencies_ms(paths["latency"])], logs.daemon_updates(paths["log"])


def run_isam2(path, factorization):
    """iSAM2 lock-step in process, as the anchor was measured (its F values match the paper's
    weights diag(tau, tau, kappa); with the files' full information iSAM2 stops with an
    indeterminate system on MITb and CSAIL): (per-step ms, final F). Raises RuntimeError if
    iSAM2 stops part way (e.g. an indeterminate system, ais2klinik; it is deterministic)."""
    import g2o_graph  # noqa: E402  (needs gtsam: only with --isam2)
    import isam2_online  # noqa: E402
    graph = g2o_graph.read_graph(path)
    times, poses, landmarks = isam2_online.run(g2o_graph.online_order(graph), "paper",
                                               factorization=factorization)
    return [1e3 * t for t in times], g2o_graph.objective(graph, poses, landmarks)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    ap.add_argument("--datasets", default=os.path.join(os.path.dirname(ROOT), "shared", "datasets", "2D"))
    ap.add_argument("--runs", type=int, default=3,
                    help="runs per dataset; each percentile is the median over the runs (default 3)")
    ap.add_argument("--isam2", action="store_true",
                    help="also run iSAM2 (GTSAM, in process, as the anchor was measured) interleaved "
                         "with ours, so both see the same machine state; needs gtsam")
    ap.add_argument("names", nargs="*", default=DEFAULT)
    args = ap.parse_args()
    if args.runs < 1:
        sys.exit("benchmark_stream: --runs must be >= 1")
    cols = ["dataset", "n", "steps", "p50 ms", "p90 ms", "p99 ms", "max ms", "certified", "final F", "batch F"]
    if args.isam2:
        # ours / live iSAM2's: the comparison that the machine's drift between
        # runs does not move (both measured in the same minutes).
        cols += ["live iSAM2 p50", "live iSAM2 p99", "live iSAM2 F", "p50 ratio", "p99 ratio"]
    cols += ["iSAM2 p50", "iSAM2 p99", "iSAM2 F"]
    print(" | ".join(cols))
    for name in args.names:
        path = os.path.join(args.datasets, name + ".g2o")
        ours, theirs = [], []
        factorization = "CHOLESKY"  # ISAM2's default
        isam2_error = None  # iSAM2 stopped part way (deterministic: not run again)
        for _ in range(args.runs):
            ms, updates = run_ours(args.build_dir, path)
            ours.append((ms, updates))
            while args.isam2 and isam2_error is None:
                try:
                    theirs.append(run_isam2(path, factorization))
                    break
                except RuntimeError as e:  # a result, not a crash
                    if factorization == "QR":
                        isam2_error = str(e)  # not run again
                        break
                    # What a GTSAM user does next (ais2klinik: indeterminate at pose 9015):
                    # the same iSAM2 with QR, slower but robust; marked in the table.
                    print(f"benchmark_stream: {name}: live iSAM2 (Cholesky) failed: {e}; "
                          "running it with QR factorization instead", file=sys.stderr)
                    factorization = "QR"

        def stat(runs, p):
            return statistics.median([logs.percentile(ms, p) if p < 1 else max(ms) for ms, _ in runs])

        updates = ours[-1][1]
        last = updates[-1]
        cert = min(sum(1 for u in ups if u["certified"]) / len(ups) for _, ups in ours)
        ref = ISAM2.get(name, ("", "", ""))
        row = [name, last["n_poses"], len(ours[-1][0]), f"{stat(ours, 0.5):.3f}", f"{stat(ours, 0.9):.3f}",
               f"{stat(ours, 0.99):.2f}", f"{stat(ours, 1.0):.1f}", f"{100 * cert:.1f}%",
               f"{last['objective']:.10g}", f"{batch_objective(args.build_dir, path):.10g}"]
        if isam2_error is not None:
            print(f"benchmark_stream: {name}: live iSAM2 ({factorization}) failed: {isam2_error}", file=sys.stderr)
            row += [f"failed {isam2_error.split(':')[0]}", "", "", "", ""]
        elif args.isam2:
            qr = " (QR)" if factorization == "QR" else ""
            row += [f"{stat(theirs, 0.5):.3f}{qr}", f"{stat(theirs, 0.99):.2f}{qr}", f"{theirs[-1][1]:.6g}",
                    f"{stat(ours, 0.5) / stat(theirs, 0.5):.2f}", f"{stat(ours, 0.99) / stat(theirs, 0.99):.2f}"]
        row += list(ref)
        print(" | ".join(str(x) for x in row), flush=True)


if __name__ == "__main__":
    main()
