"""cplslam-solve --check-exactness --json: one JSON object whose "exactness"
field carries the report (verdict, reason, evidence), parsed as JSON.

Usage: check_exactness_json.py CPLSLAM_SOLVE GRAPH"""
import json
import subprocess
import sys


def main():
    solver, graph = sys.argv[1], sys.argv[2]
    out = subprocess.run([solver, graph, "--first-poses", "200", "--check-exactness", "--json"],
                         check=True, capture_output=True, text=True).stdout
    summary = json.loads(out)
    e = summary["exactness"]
    problems = []
    if summary["n_poses"] != 200 or not summary["certified"]:
        problems.append(f"expected 200 certified poses, got {summary['n_poses']}, certified {summary['certified']}")
    if e["verdict"] != "exact" or not e["reason"].startswith("certified: "):
        problems.append(f"verdict {e['verdict']!r}, reason {e['reason']!r}")
    if e["null_dimension"] != 1 or e["optimum_rank"] != 1 or len(e["optimum_eigenvalues"]) != 1:
        problems.append(f"null dimension {e['null_dimension']}, optimum rank {e['optimum_rank']}")
    elif abs(e["optimum_eigenvalues"][0] - 200) > 1e-6:
        problems.append(f"tr W = {e['optimum_eigenvalues'][0]}, not n = 200")
    if len(e["s_eigenvalues"]) != 8 or e["null_gap"] < 100 or e["seconds"] <= 0:
        problems.append(f"s_eigenvalues {e['s_eigenvalues']}, null gap {e['null_gap']}, seconds {e['seconds']}")
    if problems:
        sys.exit("check_exactness_json: " + "; ".join(problems) + "\n" + out)
    print("check_exactness_json: exact, rank 1, null gap %.3g" % e["null_gap"])


if __name__ == "__main__":
    main()
