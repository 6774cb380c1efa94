#!/usr/bin/env python3
"""cplslamd vs GTSAM iSAM2 on the same online order of DATASET.

cplslamd: cplslam-replay --lockstep over LCM in a private network namespace (root
needed, see lcm_netns.py); per-step latency = map received - step sent (end to end).
iSAM2 (isam2_online.py): relinearizeThreshold 0.1, relinearizeSkip 1, one update +
calculateEstimate per pose, timed in process (no transport); run twice, with the
file's information ('g2o') and with the paper's weights diag(tau, tau, kappa) ('paper').

Every final estimate is scored with the same objective F (g2o_graph.py, the README's),
against F* = the certified cplslamd map's F. ATE: RMS position difference to the
cplslamd trajectory, both in the gauge of the first pose (origin, heading 0).
Prints a table; writes a PNG with the latency distributions (--png).

  sudo build/venv/bin/python scripts/compare_isam2.py ../shared/datasets/2D/intel.g2o

Latencies are not measured the same way, in iSAM2's favour: cplslamd's are end to end
(LCM round trip in the namespace included), iSAM2's are the update + calculateEstimate
call alone. iSAM2 is driven from Python (C++ underneath; landmark factors are Python
callbacks, so landmark-heavy datasets penalize it).
"""
import argparse
import os
import sys
import tempfile

import cplslam_logs as logs
import g2o_graph
import isam2_online
import lcm_netns


def latency_stats(ms):
    return {"total_s": sum(ms) / 1e3, "p50": logs.percentile(ms, 0.5), "p90": logs.percentile(ms, 0.9),
            "p99": logs.percentile(ms, 0.99), "max": max(ms) if ms else float("nan")}


def run_cplslamd(args, graph, workdir):
    paths = lcm_netns.run_lockstep(args.build_dir, args.dataset, workdir)
    est = logs.read_last_map_message(paths["map_log"], python_dir=args.lcmtypes)
    ms = [v for _, v in logs.step_latencies_ms(paths["latency"])]
    updates = logs.daemon_updates(paths["log"])
    f = g2o_graph.objective(graph, est.poses, est.landmarks)
    return {"name": "cplslamd (lock-step, LCM)", "ms": ms, "est": est, "F": f,
            "F_reported": est.info["objective"], "certified": bool(est.info["certified"]),
            "gap": est.info["relative_gap"], "solve_s": sum(u["solve_ms"] for u in updates) / 1e3,
            "maps": len(updates), "certified_maps": sum(1 for u in updates if u["certified"])}


def run_isam2(graph, steps, noise):
    name = f"iSAM2 ({noise} noise)"
    try:
        times, poses, landmarks = isam2_online.run(steps, noise)
    except (RuntimeError, ValueError) as e:
        return {"name": name, "failed": str(e)}
    est = logs.Estimate(poses, landmarks)
    pp, pl = isam2_online.polish(steps, poses, landmarks)
    return {"name": name, "ms": [1e3 * t for t in times], "est": est,
            "F": g2o_graph.objective(graph, poses, landmarks), "certified": False,
            "F_polished": g2o_graph.objective(graph, pp, pl)}


def table(rows, f_star, reference, tol):
    head = (f"{'system':<28} {'total s':>8} {'p50 ms':>8} {'p90 ms':>8} {'p99 ms':>8} {'max ms':>8} "
            f"{'final F':>13} {'(F-F*)/F*':>10} {'certified':>9} {'at F*':>6} {'ATE m':>9} {'polished':>10}")
    lines = [head, "-" * len(head)]
    for r in rows:
        if "failed" in r:
            lines.append(f"{r['name']:<28} FAILED: {r['failed']}")
            continue
        s = latency_stats(r["ms"])
        excess = (r["F"] - f_star) / f_star if f_star > 0 else float("nan")
        at_opt = "yes" if r["certified"] or excess <= tol else "no"
        polished = "" if "F_polished" not in r else f"{(r['F_polished'] - f_star) / f_star:10.2e}"
        ate = logs.ate_rmse(logs.gauge_aligned(r["est"]), reference)
        lines.append(f"{r['name']:<28} {s['total_s']:8.3f} {s['p50']:8.3f} {s['p90']:8.3f} {s['p99']:8.3f} "
                     f"{s['max']:8.2f} {r['F']:13.6f} {excess:10.2e} {'yes' if r['certified'] else 'no':>9} "
                     f"{at_opt:>6} {ate:9.2e} {polished}")
    return "\n".join(lines)


def plot(rows, title, output):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    ok = [r for r in rows if "failed" not in r]
    fig, (hist, over) = plt.subplots(1, 2, figsize=(13, 4.8))
    lo = max(1e-3, min(min(r["ms"]) for r in ok))
    hi = max(max(r["ms"]) for r in ok)
    bins = np.logspace(np.log10(lo), np.log10(hi), 60)
    for r in ok:
        s = latency_stats(r["ms"])
        hist.hist(r["ms"], bins=bins, histtype="step", lw=1.4,
                  label=f"{r['name']}: p50 {s['p50']:.3g}, p99 {s['p99']:.3g} ms")
        over.plot(logs.rolling_percentile(r["ms"], 50, 0.5), lw=1.0, label=f"{r['name']} rolling p50")
    hist.set_xscale("log")
    hist.set_xlabel("per-pose latency [ms]")
    hist.set_ylabel("poses")
    hist.legend(fontsize=7)
    hist.set_title(title, fontsize=9)
    over.set_yscale("log")
    over.set_xlabel("pose (online order)")
    over.set_ylabel("latency, rolling p50 of 50 [ms]")
    over.legend(fontsize=7)
    for ax in (hist, over):
        ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    fig.savefig(output, dpi=120)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dataset")
    ap.add_argument("--build-dir", default=os.environ.get("BUILD_DIR", os.path.join(lcm_netns.SCRIPTS, "..", "build")))
    ap.add_argument("--lcmtypes", help="generated Python types (default BUILD_DIR/lcmtypes/python)")
    ap.add_argument("--noise", choices=["g2o", "paper", "both"], default="both")
    ap.add_argument("--optimum-tol", type=float, default=1e-4,
                    help="iSAM2 counts as 'at F*' when (F - F*)/F* <= this (1e-4)")
    ap.add_argument("--png", help="latency picture (default compare_<dataset>.png)")
    ap.add_argument("--workdir", help="keep the cplslamd run's files here")
    args = ap.parse_args()
    if args.lcmtypes is None:
        args.lcmtypes = os.path.join(args.build_dir, "lcmtypes", "python")
    name = os.path.splitext(os.path.basename(args.dataset))[0]
    png = args.png or f"compare_{name}.png"
    try:
        graph = g2o_graph.read_graph(args.dataset)
        steps = g2o_graph.online_order(graph)
        workdir = args.workdir or tempfile.mkdtemp(prefix=f"compare_{name}_")
        cpl = run_cplslamd(args, graph, workdir)
        noises = ["g2o", "paper"] if args.noise == "both" else [args.noise]
        rows = [cpl] + [run_isam2(graph, steps, n) for n in noises]
    except lcm_netns.NetnsUnavailable as e:
        sys.exit(f"compare_isam2: {e} (cplslamd runs over multicast only inside a private namespace)")
    except (OSError, ValueError, RuntimeError) as e:
        sys.exit(f"compare_isam2: {e}")
    reference = logs.gauge_aligned(cpl["est"])
    f_star = cpl["F"]
    print(f"{name}: {len(steps)} poses, {len(graph.pose_edges)} pose edges, {len(graph.landmark_edges)} "
          f"landmark sightings; F* = {f_star:.9g} ({'certified' if cpl['certified'] else 'NOT certified'}, "
          f"relative gap {cpl['gap']:.2g}; daemon reported F = {cpl['F_reported']:.9g})")
    print(f"cplslamd: {cpl['maps']} maps ({cpl['certified_maps']} certified), solver time {cpl['solve_s']:.3f} s "
          f"of the end-to-end total below; files in {workdir}")
    print(table(rows, f_star, reference, args.optimum_tol))
    print(f"at F*: certified, or (F-F*)/F* <= {args.optimum_tol:g}. ATE: RMS position difference to the cplslamd "
          "map, first pose as gauge. polished: (F-F*)/F* after batch Levenberg-Marquardt from iSAM2's final "
          "estimate on the paper-weight factors (about 0: iSAM2 stopped short in the basin of F*; clearly > 0: "
          "another minimum). cplslamd latency is end to end over LCM; iSAM2's is the in-process call only.")
    plot(rows, f"{name}: per-pose latency, online order", png)
    print(f"compare_isam2: wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
