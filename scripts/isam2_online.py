"""GTSAM iSAM2 fed the online order of a graph, one update + calculateEstimate per pose.

Pose edges: BetweenFactorPose2 with a Gaussian noise model from an information matrix:
  noise="g2o"   the file's full 3x3 information (what a GTSAM user would write),
  noise="paper" diag(tau, tau, kappa): to second order the same cost as the paper's F
                (tau |dt|^2 + kappa |dtheta|^2), so both systems minimize the same thing.
Landmark sightings: GTSAM 4.3's Python API has no Pose2-Point2 relative-position factor
(BearingRangeFactor2D measures bearing and range, which would change the noise model),
so a gtsam.CustomFactor with error R_i^T (l - t_i) - s_il and analytic Jacobians is used,
with the file's 2x2 information ("g2o") or nu I ("paper").
The gauge is a tight prior (sigma 1e-6) fixing the first pose at the origin, heading 0.
"""
import time

import gtsam
import numpy as np


def pose_key(i):
    return gtsam.symbol("x", i)


def landmark_key(i):
    return gtsam.symbol("l", i)


def _pose_noise(e, noise):
    if noise == "paper":
        info = np.diag([e.tau(), e.tau(), e.kappa()])
    else:
        info = np.array(e.info, dtype=float)
    return gtsam.noiseModel.Gaussian.Information(info)


def _landmark_noise(e, noise):
    info = np.eye(2) * e.nu() if noise == "paper" else np.array(e.info, dtype=float)
    return gtsam.noiseModel.Gaussian.Information(info)


def _relative_point_error(measured):
    def error(this, values, jacobians):
        pose = values.atPose2(this.keys()[0])
        point = values.atPoint2(this.keys()[1])
        c, s = np.cos(pose.theta()), np.sin(pose.theta())
        dx, dy = point[0] - pose.x(), point[1] - pose.y()
        q = np.array([c * dx + s * dy, -s * dx + c * dy])  # point in the pose's frame
        if jacobians is not None:
            # Right perturbation pose * Exp([v, w]): dq/dv = -I, dq/dw = (q_y, -q_x); dq/dl = R^T.
            jacobians[0] = np.array([[-1.0, 0.0, q[1]], [0.0, -1.0, -q[0]]])
            jacobians[1] = np.array([[c, s], [-s, c]])
        return q - measured
    return error


def _factors(steps, noise):
    graph = gtsam.NonlinearFactorGraph()
    graph.add(gtsam.PriorFactorPose2(pose_key(steps[0].pose), gtsam.Pose2(0, 0, 0),
                                     gtsam.noiseModel.Isotropic.Sigma(3, 1e-6)))
    for step in steps:
        for e in step.odometry + step.loop_closures:
            graph.add(gtsam.BetweenFactorPose2(pose_key(e.i), pose_key(e.j), _measured_pose(e),
                                               _pose_noise(e, noise)))
        for e in step.landmarks:
            graph.add(gtsam.CustomFactor(_landmark_noise(e, noise), [pose_key(e.pose), landmark_key(e.landmark)],
                                         _relative_point_error(np.array([e.dx, e.dy]))))
    return graph


def polish(steps, poses, landmarks, noise="paper"):
    """Batch Levenberg-Marquardt on the whole graph from a given estimate (to tell whether
    an iSAM2 result merely stopped short of a minimum or sits in another basin)."""
    values = gtsam.Values()
    for k, (x, y, t) in poses.items():
        values.insert(pose_key(k), gtsam.Pose2(x, y, t))
    for k, (x, y) in landmarks.items():
        values.insert(landmark_key(k), np.array([x, y]))
    params = gtsam.LevenbergMarquardtParams()
    params.setRelativeErrorTol(1e-12)
    params.setAbsoluteErrorTol(1e-12)
    params.setMaxIterations(100)
    result = gtsam.LevenbergMarquardtOptimizer(_factors(steps, noise), values, params).optimize()
    out_p = {k: (result.atPose2(pose_key(k)).x(), result.atPose2(pose_key(k)).y(),
                 result.atPose2(pose_key(k)).theta()) for k in poses}
    out_l = {k: tuple(float(v) for v in result.atPoint2(landmark_key(k))) for k in landmarks}
    return out_p, out_l


def _measured_pose(e):
    return gtsam.Pose2(e.dx, e.dy, e.dtheta)


def _initial_pose(step, values):
    """New pose from the first edge of the step whose other end has an estimate."""
    for e in step.odometry + step.loop_closures:
        other = e.i if e.j == step.pose else e.j
        if values.exists(pose_key(other)):
            known = values.atPose2(pose_key(other))
            rel = _measured_pose(e)
            return known.compose(rel if e.i == other else rel.inverse())
    return None


def run(steps, noise="g2o", relinearize_threshold=0.1, relinearize_skip=1, factorization="CHOLESKY"):
    """Returns (per-step seconds, poses {id: (x, y, theta)}, landmarks {id: (x, y)}).
    factorization: ISAM2Params' "CHOLESKY" (its default) or "QR"."""
    params = gtsam.ISAM2Params()
    params.setFactorization(factorization)
    params.setRelinearizeThreshold(relinearize_threshold)
    params.relinearizeSkip = relinearize_skip
    isam = gtsam.ISAM2(params)
    estimate = gtsam.Values()
    seen_landmarks = set()
    times = []
    for k, step in enumerate(steps):
        graph = gtsam.NonlinearFactorGraph()
        new = gtsam.Values()
        if k == 0:
            graph.add(gtsam.PriorFactorPose2(pose_key(step.pose), gtsam.Pose2(0, 0, 0),
                                             gtsam.noiseModel.Isotropic.Sigma(3, 1e-6)))
            new.insert(pose_key(step.pose), gtsam.Pose2(0, 0, 0))
        else:
            guess = _initial_pose(step, estimate)
            if guess is None:
                raise ValueError(f"pose {step.pose} (step {k}) has no edge to an earlier pose: "
                                 "disconnected online order, not supported here")
            new.insert(pose_key(step.pose), guess)
        for e in step.odometry + step.loop_closures:
            graph.add(gtsam.BetweenFactorPose2(pose_key(e.i), pose_key(e.j), _measured_pose(e),
                                               _pose_noise(e, noise)))
        pose_now = new.atPose2(pose_key(step.pose))
        for e in step.landmarks:
            if e.landmark not in seen_landmarks and not new.exists(landmark_key(e.landmark)):
                new.insert(landmark_key(e.landmark), pose_now.transformFrom(np.array([e.dx, e.dy])))
            graph.add(gtsam.CustomFactor(_landmark_noise(e, noise), [pose_key(e.pose), landmark_key(e.landmark)],
                                         _relative_point_error(np.array([e.dx, e.dy]))))
        t0 = time.perf_counter()
        try:
            isam.update(graph, new)
            estimate = isam.calculateEstimate()
        except RuntimeError as e:
            first = next((line for line in str(e).splitlines() if line.strip()), "RuntimeError")
            symbol = next((line.strip() for line in str(e).splitlines() if "Symbol:" in line), "")
            raise RuntimeError(f"at pose {step.pose} (step {k}): {first} {symbol}".strip()) from None
        times.append(time.perf_counter() - t0)
        seen_landmarks.update(e.landmark for e in step.landmarks)
    poses = {}
    landmarks = {}
    for step in steps:
        p = estimate.atPose2(pose_key(step.pose))
        poses[step.pose] = (p.x(), p.y(), p.theta())
    for lid in seen_landmarks:
        q = estimate.atPoint2(landmark_key(lid))
        landmarks[lid] = (float(q[0]), float(q[1]))
    return times, poses, landmarks
