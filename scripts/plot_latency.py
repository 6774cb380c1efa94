#!/usr/bin/env python3
"""latency.png: per-update latency over the stream, rolling p50/p99, solve vs certify.

Top: end-to-end latency of every step (replayer's --latency file: map received minus
step sent) with rolling p50 and p99. Bottom: the daemon's time per update (its log):
the optimization part (solve_ms - certify_ms) and the certification part (certify_ms),
with the updates that extended the certificate without solving counted as 'trivial'.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import cplslam_logs as logs  # noqa: E402


def solve_certify_split(updates):
    """(map_seq, optimize ms, certify ms) per update; solve_ms includes certification."""
    return [(u["map_seq"], max(0.0, u["solve_ms"] - u["certify_ms"]), u["certify_ms"]) for u in updates]


def draw(steps, updates, window, output):
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 7), sharex=False)
    if steps:
        xs = [s for s, _ in steps]
        ys = [v for _, v in steps]
        top.scatter(xs, ys, s=2, color="0.55", label="per step")
        top.plot(xs, logs.rolling_percentile(ys, window, 0.5), color="tab:blue", label=f"rolling p50 ({window})")
        top.plot(xs, logs.rolling_percentile(ys, window, 0.99), color="tab:red", label=f"rolling p99 ({window})")
        top.set_title(f"end-to-end latency: p50 {logs.percentile(ys, 0.5):.3g} ms, "
                      f"p99 {logs.percentile(ys, 0.99):.3g} ms, max {max(ys):.3g} ms")
    top.set_yscale("log")
    top.set_xlabel("step (pose in online order)")
    top.set_ylabel("latency [ms]")
    top.grid(True, which="both", lw=0.3)
    top.legend(loc="upper left", fontsize=8)

    split = solve_certify_split(updates)
    seq = [s for s, _, _ in split]
    opt = [o for _, o, _ in split]
    cert = [c for _, _, c in split]
    trivial = sum(1 for u in updates if u.get("trivial"))
    total = [o + c for o, c in zip(opt, cert)]
    bottom.plot(seq, total, lw=0.6, color="tab:blue",
                label=f"whole solve (optimize {sum(opt) / 1e3:.2f} s + certify {sum(cert) / 1e3:.2f} s)")
    bottom.plot(seq, cert, lw=0.6, color="tab:orange", label=f"of which certify ({sum(cert) / 1e3:.2f} s)")
    bottom.set_ylim(bottom=0)
    bottom.set_title(f"daemon time per update ({len(updates)} updates, {trivial} trivial: certificate "
                     f"extended without a solve)")
    bottom.set_xlabel("map sequence")
    bottom.set_ylabel("solve time [ms]")
    bottom.grid(True, lw=0.3)
    bottom.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(output, dpi=120)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--log", required=True, help="cplslamd JSON Lines log")
    ap.add_argument("--latency", required=True, help="cplslam-replay --latency file")
    ap.add_argument("--window", type=int, default=100, help="rolling window in steps")
    ap.add_argument("--output", default="latency.png")
    args = ap.parse_args()
    try:
        draw(logs.step_latencies_ms(args.latency), logs.daemon_updates(args.log), args.window, args.output)
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"plot_latency: {e}")
    print(f"plot_latency: wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
