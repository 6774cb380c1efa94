#!/usr/bin/env python3
"""map.png: the certified trajectory and landmarks, and the ground truth when given.

The map comes from g2o vertices (--map, e.g. cplslam-replay --final-map) or from the
last certified_map_t of an LCM log (--map-log, decoded with the lcm-gen Python types).
The map is drawn in the gauge of the solver (the first pose at the origin, heading 0);
the ground truth is moved onto it by the rigid motion that best fits the trajectories
(least squares over all poses), so drift shows as it is rather than as a rotation.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import cplslam_logs as logs  # noqa: E402


def load_map(args):
    if args.map_log:
        return logs.read_last_map_message(args.map_log, args.channel, args.lcmtypes)
    return logs.read_g2o_estimate(args.map)


def draw(est, truth, output, title):
    fig, ax = plt.subplots(figsize=(8, 8))
    if truth is not None:
        ids = sorted(truth.poses)
        ax.plot([truth.poses[k][0] for k in ids], [truth.poses[k][1] for k in ids],
                color="0.6", lw=1.0, label="ground truth trajectory")
        if truth.landmarks:
            ax.scatter([p[0] for p in truth.landmarks.values()], [p[1] for p in truth.landmarks.values()],
                       marker="x", s=30, color="0.4", label="ground truth landmarks")
    ids = sorted(est.poses)
    ax.plot([est.poses[k][0] for k in ids], [est.poses[k][1] for k in ids],
            color="tab:blue", lw=0.8, label=f"certified trajectory ({len(ids)} poses)")
    if est.landmarks:
        ax.scatter([p[0] for p in est.landmarks.values()], [p[1] for p in est.landmarks.values()],
                   marker="o", s=14, facecolors="none", edgecolors="tab:green",
                   label=f"landmarks ({len(est.landmarks)})")
    ax.scatter([0], [0], marker="^", color="tab:red", zorder=5, label="first pose (gauge)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(output, dpi=120)
    plt.close(fig)


def title_of(est):
    info = est.info
    if "certified" not in info:
        return "map"
    state = "CERTIFIED" if info["certified"] else "NOT certified"
    return f"map #{int(info.get('map_sequence', -1))}: {state}, F = {info.get('objective', float('nan')):.6g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--map", help="g2o file with VERTEX_SE2 / VERTEX_XY lines")
    src.add_argument("--map-log", help="LCM log holding certified_map_t messages (the last is drawn)")
    ap.add_argument("--channel", default="CPLSLAM_MAP")
    ap.add_argument("--lcmtypes", help="folder of the generated Python types (BUILD_DIR/lcmtypes/python)")
    ap.add_argument("--ground-truth", help="TUM trajectory (timestamp = pose id)")
    ap.add_argument("--ground-truth-landmarks", help="'id x y seen' file")
    ap.add_argument("--output", default="map.png")
    args = ap.parse_args()
    try:
        est = logs.gauge_aligned(load_map(args))
        truth = None
        if args.ground_truth:
            truth = logs.Estimate(logs.read_tum(args.ground_truth))
            if args.ground_truth_landmarks:
                truth.landmarks = logs.read_landmarks_txt(args.ground_truth_landmarks)
            truth = logs.best_fit_aligned(truth, est)
        draw(est, truth, args.output, title_of(est))
    except (OSError, ValueError) as e:
        sys.exit(f"plot_map: {e}")
    print(f"plot_map: wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
