#!/usr/bin/env python3
"""Summary of a demo run from the daemon's JSON Lines log, the replayer's
per-step latency file and the final map; also writes the map as TUM.

Prints poses, landmarks, maps published, certification rate, end-to-end
latency p50/p99, final objective and relative gap. Standard library only
(the log readers are cplslam_logs.py's, beside this script).
Exit code 1 if the final map is not certified or a file is missing.
"""
import argparse
import json
import math
import sys

import cplslam_logs as logs


def map_to_tum(map_path, tum_path):
    """VERTEX_SE2 id x y theta -> 'id x y 0 qx qy qz qw' (yaw about z)."""
    n = 0
    with open(map_path) as src, open(tum_path, "w") as dst:
        for line in src:
            t = line.split()
            if t and t[0] == "VERTEX_SE2":
                yaw = float(t[4])
                dst.write(f"{t[1]} {t[2]} {t[3]} 0 0 0 {math.sin(yaw / 2):.17g} {math.cos(yaw / 2):.17g}\n")
                n += 1
    return n


def summarize(log_path, latency_path):
    updates = logs.daemon_updates(log_path)
    latencies = [ms for _, ms in logs.step_latencies_ms(latency_path)]
    last = updates[-1]
    certified = sum(1 for e in updates if e.get("certified"))
    return {
        "poses": last["n_poses"],
        "landmarks": last["n_landmarks"],
        "maps": len(updates),
        "certified_maps": certified,
        "certification_rate": certified / len(updates),
        "latency_p50_ms": logs.percentile(latencies, 0.5),
        "latency_p99_ms": logs.percentile(latencies, 0.99),
        "final_objective": last["objective"],
        "final_relative_gap": last["relative_gap"],
        "final_certified": bool(last.get("certified")),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--log", required=True)
    ap.add_argument("--latency", required=True)
    ap.add_argument("--map", required=True)
    ap.add_argument("--tum")
    ap.add_argument("--json", action="store_true", help="print the summary as JSON")
    args = ap.parse_args()
    try:
        s = summarize(args.log, args.latency)
        if args.tum:
            map_to_tum(args.map, args.tum)
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"demo_summary: {e}")
    if args.json:
        print(json.dumps(s))
    else:
        print(f"poses {s['poses']}, landmarks {s['landmarks']}")
        print(f"maps published {s['maps']}, certified {s['certified_maps']} "
              f"({100 * s['certification_rate']:.1f}%)")
        print(f"end-to-end latency p50 {s['latency_p50_ms']:.2f} ms, p99 {s['latency_p99_ms']:.2f} ms")
        print(f"final objective F {s['final_objective']:.10g}, relative gap {s['final_relative_gap']:.2g}, "
              f"{'CERTIFIED' if s['final_certified'] else 'NOT certified'}")
    return 0 if s["final_certified"] else 1


if __name__ == "__main__":
    sys.exit(main())
