"""Unit tests of the plotting, log-parsing and objective scripts in scripts/ on the small
fixed files in tests/data/scripts/. Exit code 77 (skipped) if matplotlib is missing.

Usage: plots_test.py [WORKDIR]   (CPLSLAM_LCMTYPES_PYTHON_DIR enables the LCM-log test)
"""
import math
import os
import subprocess
import sys
import tempfile
import unittest

try:
    import matplotlib  # noqa: F401
except ImportError:
    print("SKIP: matplotlib is not importable (run scripts/setup_python.sh)")
    sys.exit(77)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
SCRIPTS = os.path.join(ROOT, "scripts")
DATA = os.path.join(ROOT, "tests", "data", "scripts")
sys.path.insert(0, SCRIPTS)

import cplslam_logs as logs  # noqa: E402
import g2o_graph  # noqa: E402
import plot_certification  # noqa: E402
import plot_latency  # noqa: E402

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
WORKDIR = sys.argv.pop(1) if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="plots_test_")


def data(name):
    return os.path.join(DATA, name)


def run_script(name, *args):
    return subprocess.run([sys.executable, os.path.join(SCRIPTS, name), *args],
                          capture_output=True, text=True, timeout=60)


class LogParsing(unittest.TestCase):
    def test_daemon_updates_skip_non_maps_and_other_events(self):
        u = logs.daemon_updates(data("cplslamd.jsonl"))
        self.assertEqual([x["map_seq"] for x in u], [0, 1, 2, 3])
        self.assertEqual([x["rank"] for x in u], [2, 2, 3, 2])
        self.assertEqual(sum(x["escalations"] for x in u), 3)
        self.assertEqual([x["certified"] for x in u], [True, True, False, True])

    def test_solve_certify_split(self):
        split = plot_latency.solve_certify_split(logs.daemon_updates(data("cplslamd.jsonl")))
        self.assertEqual(split, [(0, 1.5, 0.5), (1, 0.01, 0), (2, 5.0, 3.0), (3, 3.75, 1.25)])

    def test_cumulative_certification_rate(self):
        rate = plot_certification.cumulative_rate(logs.daemon_updates(data("cplslamd.jsonl")))
        self.assertEqual(rate, [1.0, 1.0, 2 / 3, 0.75])

    def test_step_latencies(self):
        lat = logs.step_latencies_ms(data("latency.jsonl"))
        self.assertEqual([s for s, _ in lat], [1, 2, 3, 4])
        for (_, got), want in zip(lat, [1.0, 2.0, 10.0, 4.0]):
            self.assertAlmostEqual(got, want, places=12)

    def test_percentiles(self):
        v = [1.0, 2.0, 10.0, 4.0]
        self.assertEqual(logs.percentile(v, 0.5), 4.0)   # nearest rank: index round(1.5) = 2 of [1, 2, 4, 10]
        self.assertEqual(logs.percentile(v, 0.99), 10.0)
        self.assertEqual(logs.percentile(v, 0.0), 1.0)
        self.assertTrue(math.isnan(logs.percentile([], 0.5)))
        self.assertEqual(logs.rolling_percentile(v, 2, 1.0), [1.0, 2.0, 10.0, 10.0])

    def test_bad_json_names_file_and_line(self):
        bad = os.path.join(WORKDIR, "bad.jsonl")
        with open(bad, "w") as f:
            f.write('{"event":"start","utime":1}\n{"event": nope}\n')
        with self.assertRaisesRegex(ValueError, r"bad\.jsonl:2: not a JSON object"):
            logs.read_jsonl(bad)

    def test_log_without_maps_is_an_error(self):
        empty = os.path.join(WORKDIR, "nomaps.jsonl")
        with open(empty, "w") as f:
            f.write('{"event":"start","utime":1,"message":"x"}\n')
        r = run_script("plot_certification.py", "--log", empty, "--output", os.path.join(WORKDIR, "x.png"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("nomaps.jsonl: no published map in the log", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(WORKDIR, "x.png")))


class MapsAndGauge(unittest.TestCase):
    def test_g2o_estimate_with_certificate_header(self):
        est = logs.read_g2o_estimate(data("map.g2o"))
        self.assertEqual(sorted(est.poses), [0, 1, 2, 3])
        self.assertEqual(est.landmarks, {0: (0.5, 0.5), 7: (2.0, 0.0)})
        self.assertEqual(est.info["certified"], 1.0)
        self.assertEqual(est.info["objective"], 1.25)
        self.assertEqual(est.info["num_measurements"], 6)

    def test_ground_truth_in_the_first_pose_frame_equals_the_map(self):
        est = logs.gauge_aligned(logs.read_g2o_estimate(data("map.g2o")))
        truth = logs.Estimate(logs.read_tum(data("truth.tum")), logs.read_landmarks_txt(data("truth.landmarks.txt")))
        self.assertEqual(sorted(truth.landmarks), [0, 7])  # landmark 9 was never seen
        self.assertAlmostEqual(truth.poses[0][2], math.pi / 2, places=12)
        aligned = logs.gauge_aligned(truth, est.poses)
        for k in est.poses:
            for a, b in zip(aligned.poses[k][:2], est.poses[k][:2]):
                self.assertAlmostEqual(a, b, places=12)
            d = aligned.poses[k][2] - est.poses[k][2]
            self.assertAlmostEqual(math.sin(d), 0.0, places=12)
            self.assertAlmostEqual(math.cos(d), 1.0, places=12)
        for k in est.landmarks:
            for a, b in zip(aligned.landmarks[k], est.landmarks[k]):
                self.assertAlmostEqual(a, b, places=12)
        self.assertAlmostEqual(logs.ate_rmse(aligned, est), 0.0, places=12)

    def test_ate(self):
        a = logs.Estimate({0: (0, 0, 0), 1: (1, 0, 0), 2: (2, 0, 0)})
        b = logs.Estimate({0: (0, 0, 0), 1: (1, 3, 0), 2: (2, 4, 0), 5: (9, 9, 0)})
        self.assertAlmostEqual(logs.ate_rmse(a, b), math.sqrt(25 / 3), places=12)

    def test_tum_with_wrong_field_count(self):
        bad = os.path.join(WORKDIR, "bad.tum")
        with open(bad, "w") as f:
            f.write("0 0 0 0 0 0 0 1\n1 2 3\n")
        with self.assertRaisesRegex(ValueError, r"bad\.tum:2: a TUM line has 8 fields"):
            logs.read_tum(bad)


class Objective(unittest.TestCase):
    def test_paper_objective_by_hand(self):
        g = g2o_graph.read_graph(data("graph.g2o"))
        poses = {0: (0, 0, 0), 1: (1, 0, 0), 2: (1, 1, math.pi / 2)}
        f = g2o_graph.objective(g, poses, {5: (1.5, 0.75)})
        # edges: 0 + tau 2 * |(-1,-1)|^2 + (tau 1 * 4 + kappa 2 * (2 + 2 sin 1.5)) + nu 3.2 * 0.5^2
        self.assertAlmostEqual(f, 12.8 + 4 * math.sin(1.5), places=12)

    def test_online_order(self):
        steps = g2o_graph.online_order(g2o_graph.read_graph(data("graph.g2o")))
        self.assertEqual([s.pose for s in steps], [0, 1, 2])
        self.assertEqual([(e.i, e.j) for e in steps[2].odometry], [(2, 1)])
        self.assertEqual([(e.i, e.j) for e in steps[2].loop_closures], [(2, 0)])
        self.assertEqual([e.landmark for e in steps[1].landmarks], [5])

    def test_unknown_tag_names_the_line(self):
        bad = os.path.join(WORKDIR, "bad.g2o")
        with open(bad, "w") as f:
            f.write("EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nFIX 0\n")
        with self.assertRaisesRegex(ValueError, r"bad\.g2o:2: unknown tag 'FIX'"):
            g2o_graph.read_graph(bad)


class Pictures(unittest.TestCase):
    def assert_png(self, path):
        self.assertTrue(os.path.isfile(path), path)
        self.assertGreater(os.path.getsize(path), 1000)
        with open(path, "rb") as f:
            self.assertEqual(f.read(8), PNG_SIGNATURE)

    def test_map_png(self):
        out = os.path.join(WORKDIR, "map.png")
        r = run_script("plot_map.py", "--map", data("map.g2o"), "--ground-truth", data("truth.tum"),
                       "--ground-truth-landmarks", data("truth.landmarks.txt"), "--output", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_png(out)

    def test_latency_png(self):
        out = os.path.join(WORKDIR, "latency.png")
        r = run_script("plot_latency.py", "--log", data("cplslamd.jsonl"), "--latency", data("latency.jsonl"),
                       "--window", "2", "--output", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_png(out)

    def test_certification_png(self):
        out = os.path.join(WORKDIR, "certification.png")
        r = run_script("plot_certification.py", "--log", data("cplslamd.jsonl"), "--output", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_png(out)

    def test_map_from_an_lcm_log(self):
        types_dir = os.environ.get("CPLSLAM_LCMTYPES_PYTHON_DIR")
        try:
            import lcm
            certified_map_t = logs.import_lcmtypes(types_dir)
        except (ImportError, ValueError) as e:
            self.skipTest(f"no lcm module or generated types: {e}")
        est = logs.read_g2o_estimate(data("map.g2o"))
        path = os.path.join(WORKDIR, "maps.lcmlog")
        log = lcm.EventLog(path, "w", overwrite=True)
        for seq, certified in ((0, False), (1, True)):
            m = certified_map_t()
            m.map_sequence, m.certified, m.objective, m.relative_gap = seq, certified, 1.25, 2e-6
            ids = sorted(est.poses)
            m.num_poses, m.pose_ids = len(ids), ids
            m.x, m.y, m.theta = ([est.poses[k][i] for k in ids] for i in range(3))
            lids = sorted(est.landmarks)
            m.num_landmarks, m.landmark_ids = len(lids), lids
            m.landmark_x, m.landmark_y = ([est.landmarks[k][i] for k in lids] for i in range(2))
            log.write_event(seq, "CPLSLAM_MAP", m.encode())
            log.write_event(seq, "CPLSLAM_STATUS", b"not a map")
        log.close()
        got = logs.read_last_map_message(path, python_dir=types_dir)
        self.assertEqual(got.info["map_sequence"], 1)
        self.assertEqual(got.info["certified"], 1.0)
        self.assertEqual(got.poses, est.poses)
        self.assertEqual(got.landmarks, est.landmarks)
        out = os.path.join(WORKDIR, "map_from_log.png")
        r = run_script("plot_map.py", "--map-log", path, "--output", out,
                       *(["--lcmtypes", types_dir] if types_dir else []))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_png(out)


if __name__ == "__main__":
    os.makedirs(WORKDIR, exist_ok=True)
    unittest.main(verbosity=2)
