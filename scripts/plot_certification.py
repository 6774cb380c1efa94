#!/usr/bin/env python3
"""certification.png: per update the staircase rank, rank escalations and whether the
map was certified, and the cumulative certification rate (from the daemon's log)."""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

import cplslam_logs as logs  # noqa: E402


def cumulative_rate(updates):
    out, certified = [], 0
    for i, u in enumerate(updates, 1):
        certified += 1 if u["certified"] else 0
        out.append(certified / i)
    return out


def draw(updates, output):
    seq = [u["map_seq"] for u in updates]
    fig, (ax_rank, ax_esc, ax_cert, ax_rate) = plt.subplots(
        4, 1, figsize=(10, 8), sharex=True, gridspec_kw={"height_ratios": [2, 1.5, 1, 2]})
    ax_rank.step(seq, [u["rank"] for u in updates], where="mid", color="tab:blue")
    ax_rank.set_ylabel("rank")
    ax_rank.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax_rank.set_ylim(0.5, max(u["rank"] for u in updates) + 0.5)
    ax_rank.grid(True, lw=0.3)
    esc = [u["escalations"] for u in updates]
    ax_esc.bar(seq, esc, width=1.0, color="tab:purple")
    ax_esc.set_ylabel("escalations")
    ax_esc.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax_esc.set_ylim(0, max(1, max(esc)) + 0.5)
    ax_esc.set_title(f"rank escalations: {sum(esc)} in {sum(1 for e in esc if e)} updates", fontsize=9)
    ok = [s for s, u in zip(seq, updates) if u["certified"]]
    bad = [s for s, u in zip(seq, updates) if not u["certified"]]
    ax_cert.scatter(ok, [1] * len(ok), marker="|", color="tab:green", label=f"certified ({len(ok)})")
    ax_cert.scatter(bad, [0] * len(bad), marker="|", color="tab:red", label=f"not certified ({len(bad)})")
    ax_cert.set_yticks([0, 1], ["no", "yes"])
    ax_cert.set_ylim(-0.5, 1.5)
    ax_cert.set_ylabel("certified")
    ax_cert.legend(loc="center right", fontsize=8)
    rate = cumulative_rate(updates)
    ax_rate.plot(seq, [100 * r for r in rate], color="tab:green")
    ax_rate.set_ylabel("cumulative\ncertified [%]")
    ax_rate.set_xlabel("map sequence")
    ax_rate.set_ylim(min(95.0, 100 * min(rate) - 1), 100.5)
    ax_rate.grid(True, lw=0.3)
    ax_rank.set_title(f"{len(updates)} maps, {100 * rate[-1]:.2f}% certified; last map "
                      f"{'CERTIFIED' if updates[-1]['certified'] else 'NOT certified'}")
    fig.tight_layout()
    fig.savefig(output, dpi=120)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--log", required=True, help="cplslamd JSON Lines log")
    ap.add_argument("--output", default="certification.png")
    args = ap.parse_args()
    try:
        draw(logs.daemon_updates(args.log), args.output)
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"plot_certification: {e}")
    print(f"plot_certification: wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
