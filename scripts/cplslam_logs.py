"""Readers shared by the plotting and comparison scripts (standard library only).

- the daemon's JSON Lines log (daemon/README.md, "Log"),
- the replayer's per-step latency file (replay/README.md, "Stream"),
- maps as g2o vertices (cplslam-replay --final-map, cplslam-solve --output),
  TUM trajectories and `id x y seen` landmark files (the simulator's ground truth),
- the last certified_map_t of an LCM log, decoded with the lcm-gen Python types,
- the gauge used everywhere: first pose at the origin with heading 0.

Every reader raises ValueError naming file:line and what is wrong.
"""
import importlib
import json
import math
import os
import sys


class Estimate:
    """Poses {id: (x, y, theta)} and landmarks {id: (x, y)}; `info` holds the
    certificate fields when the source carries them (certified, objective, ...)."""

    def __init__(self, poses=None, landmarks=None, info=None):
        self.poses = poses if poses is not None else {}
        self.landmarks = landmarks if landmarks is not None else {}
        self.info = info if info is not None else {}


def read_jsonl(path):
    records = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                records.append(json.loads(line))
            except json.JSONDecodeError as e:
                raise ValueError(f"{path}:{n}: not a JSON object ({e.msg})") from None
    return records


def daemon_updates(path):
    """The daemon log's `update` lines that published a map (map_seq >= 0), in order."""
    updates = [r for r in read_jsonl(path) if r.get("event") == "update" and r.get("map_seq", -1) >= 0]
    if not updates:
        raise ValueError(f"{path}: no published map in the log")
    for u in updates:
        for key in ("map_seq", "solve_ms", "certify_ms", "rank", "escalations", "certified"):
            if key not in u:
                raise ValueError(f"{path}: update map_seq={u.get('map_seq')} has no '{key}'")
    return updates


def step_latencies_ms(path):
    """(step, latency in ms) for every step of the replayer's latency file that got a map."""
    out = []
    for r in read_jsonl(path):
        if r.get("latency_s") is not None:
            out.append((int(r["step"]), 1e3 * float(r["latency_s"])))
    return out


def percentile(values, p):
    """Nearest-rank percentile, p in [0, 1] (demo_summary.py and the benchmarks use it)."""
    if not values:
        return float("nan")
    v = sorted(values)
    return v[min(len(v) - 1, int(round(p * (len(v) - 1))))]


def rolling_percentile(values, window, p):
    """percentile() of values[max(0, i-window+1) : i+1] for every i."""
    return [percentile(values[max(0, i - window + 1):i + 1], p) for i in range(len(values))]


def _numbers(path, n, tokens, count):
    try:
        return [float(t) for t in tokens[:count]]
    except ValueError:
        raise ValueError(f"{path}:{n}: expected {count} numbers, got '{' '.join(tokens)}'") from None


def read_g2o_estimate(path):
    """VERTEX_SE2 / VERTEX_XY lines; '# certified_map_t k=v ...' header comments into info."""
    est = Estimate()
    with open(path) as f:
        for n, line in enumerate(f, 1):
            t = line.split()
            if not t:
                continue
            if t[0] == "#":
                for kv in t[1:]:
                    if "=" in kv:
                        k, v = kv.split("=", 1)
                        est.info[k] = float(v)
            elif t[0] == "VERTEX_SE2":
                if len(t) < 5:
                    raise ValueError(f"{path}:{n}: VERTEX_SE2 needs id x y theta")
                x, y, th = _numbers(path, n, t[2:], 3)
                est.poses[int(t[1])] = (x, y, th)
            elif t[0] == "VERTEX_XY":
                if len(t) < 4:
                    raise ValueError(f"{path}:{n}: VERTEX_XY needs id x y")
                x, y = _numbers(path, n, t[2:], 2)
                est.landmarks[int(t[1])] = (x, y)
    if not est.poses:
        raise ValueError(f"{path}: no VERTEX_SE2 line")
    return est


def read_tum(path):
    """TUM 'stamp tx ty tz qx qy qz qw' (stamp = pose id) -> {id: (x, y, yaw)}."""
    poses = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            if len(t) != 8:
                raise ValueError(f"{path}:{n}: a TUM line has 8 fields, this one {len(t)}")
            stamp, x, y, _, qx, qy, qz, qw = _numbers(path, n, t, 8)
            yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
            poses[int(round(stamp))] = (x, y, yaw)
    return poses


def read_landmarks_txt(path, only_seen=True):
    """'id x y seen' lines -> {id: (x, y)}; landmarks with seen = 0 are left out by default."""
    out = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            if len(t) < 3:
                raise ValueError(f"{path}:{n}: expected 'id x y seen'")
            x, y = _numbers(path, n, t[1:], 2)
            if only_seen and len(t) > 3 and float(t[3]) == 0:
                continue
            out[int(t[0])] = (x, y)
    return out


def in_frame_of(est, pose_id):
    """The estimate expressed in the frame of pose `pose_id` (which becomes (0, 0, 0))."""
    x0, y0, t0 = est.poses[pose_id]
    c, s = math.cos(t0), math.sin(t0)

    def point(x, y):
        dx, dy = x - x0, y - y0
        return (c * dx + s * dy, -s * dx + c * dy)

    poses = {}
    for k, (x, y, th) in est.poses.items():
        px, py = point(x, y)
        poses[k] = (px, py, math.atan2(math.sin(th - t0), math.cos(th - t0)))
    landmarks = {k: point(x, y) for k, (x, y) in est.landmarks.items()}
    return Estimate(poses, landmarks, dict(est.info))


def gauge_aligned(est, reference_ids=None):
    """In the frame of the first pose (smallest id, or smallest id also in reference_ids)."""
    ids = sorted(est.poses if reference_ids is None else set(est.poses) & set(reference_ids))
    if not ids:
        raise ValueError("no pose in common to fix the gauge")
    return in_frame_of(est, ids[0])


def best_fit_aligned(est, reference):
    """`est` moved by the rigid planar motion that best fits its positions onto
    `reference`'s over their common pose ids (least squares, 2D Kabsch)."""
    common = sorted(set(est.poses) & set(reference.poses))
    if not common:
        raise ValueError("no pose in common to align")
    n = len(common)
    ax = sum(est.poses[k][0] for k in common) / n
    ay = sum(est.poses[k][1] for k in common) / n
    bx = sum(reference.poses[k][0] for k in common) / n
    by = sum(reference.poses[k][1] for k in common) / n
    dot = cross = 0.0
    for k in common:
        px, py = est.poses[k][0] - ax, est.poses[k][1] - ay
        qx, qy = reference.poses[k][0] - bx, reference.poses[k][1] - by
        dot += px * qx + py * qy
        cross += px * qy - py * qx
    phi = math.atan2(cross, dot)
    c, s = math.cos(phi), math.sin(phi)

    def point(x, y):
        dx, dy = x - ax, y - ay
        return (c * dx - s * dy + bx, s * dx + c * dy + by)

    poses = {k: (*point(x, y), math.atan2(math.sin(th + phi), math.cos(th + phi)))
             for k, (x, y, th) in est.poses.items()}
    landmarks = {k: point(x, y) for k, (x, y) in est.landmarks.items()}
    return Estimate(poses, landmarks, dict(est.info))


def ate_rmse(a, b):
    """Root mean square position difference over the poses both estimates have."""
    common = sorted(set(a.poses) & set(b.poses))
    if not common:
        return float("nan")
    sq = sum((a.poses[k][0] - b.poses[k][0]) ** 2 + (a.poses[k][1] - b.poses[k][1]) ** 2 for k in common)
    return math.sqrt(sq / len(common))


def import_lcmtypes(python_dir=None):
    """The generated certified_map_t class (lcmtypes/CMakeLists.txt puts the `cplslam`
    package in BUILD_DIR/lcmtypes/python); python_dir or $CPLSLAM_LCMTYPES_PYTHON_DIR or
    $BUILD_DIR. Imported as a module, so it does not depend on the package's __init__.py."""
    candidates = [python_dir, os.environ.get("CPLSLAM_LCMTYPES_PYTHON_DIR")]
    if os.environ.get("BUILD_DIR"):
        candidates.append(os.path.join(os.environ["BUILD_DIR"], "lcmtypes", "python"))
    candidates.append(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "lcmtypes", "python"))
    for d in candidates:
        if d and os.path.isfile(os.path.join(d, "cplslam", "certified_map_t.py")):
            if d not in sys.path:
                sys.path.insert(0, d)
            return importlib.import_module("cplslam.certified_map_t").certified_map_t
    raise ValueError("generated Python LCM types not found: pass --lcmtypes BUILD_DIR/lcmtypes/python")


def estimate_from_map_message(msg):
    poses = {int(k): (x, y, t) for k, x, y, t in zip(msg.pose_ids, msg.x, msg.y, msg.theta)}
    landmarks = {int(k): (x, y) for k, x, y in zip(msg.landmark_ids, msg.landmark_x, msg.landmark_y)}
    info = {"map_sequence": msg.map_sequence, "certified": float(bool(msg.certified)),
            "objective": msg.objective, "lower_bound": msg.lower_bound,
            "relative_gap": msg.relative_gap, "rank": msg.rank,
            "num_measurements": msg.num_measurements}
    return Estimate(poses, landmarks, info)


def read_last_map_message(lcmlog_path, channel="CPLSLAM_MAP", python_dir=None):
    """The last certified_map_t on `channel` in an LCM log file (needs the `lcm` module)."""
    certified_map_t = import_lcmtypes(python_dir)
    import lcm
    last = None
    log = lcm.EventLog(lcmlog_path, "r")
    for event in log:
        if event.channel == channel:
            last = event.data
    log.close()
    if last is None:
        raise ValueError(f"{lcmlog_path}: no message on {channel}")
    return estimate_from_map_message(certified_map_t.decode(last))
