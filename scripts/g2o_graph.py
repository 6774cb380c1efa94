"""A g2o measurement graph in Python: parsing, the online order and the paper's objective.

Reads EDGE_SE2 (pose edges, g2o information order xx xy xt yy yt tt), EDGE2 (TORO:
xx xy yy tt xt yt), LANDMARK2 / EDGE_SE2_XY (pose landmark dx dy I11 I12 I22); vertex
lines are ignored (an initial guess). The online order is replay/online_order.h's
(poses in ascending id; with pose k: odometry to the previous pose, loop closures to
earlier poses, landmark sightings from k; file order within a step). The objective is

  F = sum kappa |z_j - z_i zt_ij|^2 + tau |c_j - c_i - z_i ct_ij|^2 + sum nu |s_l - c_i - z_i st_il|^2

with kappa = 2 I_tt, tau = 2 / trace(I_xy^-1), nu = 2 / trace(I_l^-1) (the README's).
"""
import math
from dataclasses import dataclass, field


@dataclass
class PoseEdge:
    i: int
    j: int
    dx: float
    dy: float
    dtheta: float
    info: tuple  # 3x3 rows over (x, y, theta)

    def kappa(self):
        return 2.0 * self.info[2][2]

    def tau(self):
        return 2.0 / _trace_inverse_2x2(self.info[0][0], self.info[0][1], self.info[1][1])


@dataclass
class LandmarkEdge:
    pose: int
    landmark: int
    dx: float
    dy: float
    info: tuple  # 2x2 rows over (x, y)

    def nu(self):
        return 2.0 / _trace_inverse_2x2(self.info[0][0], self.info[0][1], self.info[1][1])


@dataclass
class Step:
    pose: int
    odometry: list = field(default_factory=list)
    loop_closures: list = field(default_factory=list)
    landmarks: list = field(default_factory=list)


@dataclass
class Graph:
    pose_edges: list = field(default_factory=list)
    landmark_edges: list = field(default_factory=list)


def _trace_inverse_2x2(a, b, d):
    det = a * d - b * b
    return (a + d) / det


def _sym3(xx, xy, xt, yy, yt, tt):
    return ((xx, xy, xt), (xy, yy, yt), (xt, yt, tt))


def read_graph(path):
    g = Graph()
    with open(path) as f:
        for n, line in enumerate(f, 1):
            t = line.split()
            if not t or t[0].startswith("#") or t[0].startswith("VERTEX"):
                continue
            tag, need = t[0], {"EDGE_SE2": 12, "EDGE2": 12, "LANDMARK2": 8, "EDGE_SE2_XY": 8}.get(t[0])
            if need is None:
                raise ValueError(f"{path}:{n}: unknown tag '{tag}'")
            if len(t) < need:
                raise ValueError(f"{path}:{n}: {tag} needs {need - 1} fields, got {len(t) - 1}")
            try:
                a, b = int(t[1]), int(t[2])
                v = [float(x) for x in t[3:need]]
            except ValueError:
                raise ValueError(f"{path}:{n}: {tag} with a field that is not a number") from None
            if not all(math.isfinite(x) for x in v):
                raise ValueError(f"{path}:{n}: {tag} with a non-finite value")
            if tag == "EDGE_SE2":
                g.pose_edges.append(PoseEdge(a, b, v[0], v[1], v[2], _sym3(*v[3:9])))
            elif tag == "EDGE2":  # TORO: xx xy yy tt xt yt
                xx, xy, yy, tt, xt, yt = v[3:9]
                g.pose_edges.append(PoseEdge(a, b, v[0], v[1], v[2], _sym3(xx, xy, xt, yy, yt, tt)))
            else:
                g.landmark_edges.append(LandmarkEdge(a, b, v[0], v[1], ((v[2], v[3]), (v[3], v[4]))))
    if not g.pose_edges:
        raise ValueError(f"{path}: no pose edge")
    return g


def online_order(g):
    ids = sorted({e.i for e in g.pose_edges} | {e.j for e in g.pose_edges} | {e.pose for e in g.landmark_edges})
    rank = {p: k for k, p in enumerate(ids)}
    steps = [Step(p) for p in ids]
    for e in g.pose_edges:
        lo, hi = sorted((rank[e.i], rank[e.j]))
        (steps[hi].odometry if lo + 1 == hi else steps[hi].loop_closures).append(e)
    for e in g.landmark_edges:
        steps[rank[e.pose]].landmarks.append(e)
    return steps


def objective(g, poses, landmarks):
    """F of an estimate: poses {id: (x, y, theta)}, landmarks {id: (x, y)}."""
    total = 0.0
    for e in g.pose_edges:
        xi, yi, ti = poses[e.i]
        xj, yj, tj = poses[e.j]
        c, s = math.cos(ti), math.sin(ti)
        rx = xj - xi - (c * e.dx - s * e.dy)
        ry = yj - yi - (s * e.dx + c * e.dy)
        rot = 2.0 - 2.0 * math.cos(tj - ti - e.dtheta)  # |z_j - z_i zt|^2
        total += e.kappa() * rot + e.tau() * (rx * rx + ry * ry)
    for e in g.landmark_edges:
        xi, yi, ti = poses[e.pose]
        lx, ly = landmarks[e.landmark]
        c, s = math.cos(ti), math.sin(ti)
        rx = lx - xi - (c * e.dx - s * e.dy)
        ry = ly - yi - (s * e.dx + c * e.dy)
        total += e.nu() * (rx * rx + ry * ry)
    return total
