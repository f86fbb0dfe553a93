"""Time-optimal timing of a joint path under velocity and acceleration limits (toppra).

Morrison et al. 2019 time the final descent of a grasp along a joint path; we use TOPP-RA
(Pham & Pham, "A new approach to time-optimal path parameterization based on reachability
analysis", T-RO 2018) through the ``toppra`` package. Pure numpy + toppra: no simulator,
so a real robot can reuse it.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

#: Franka Panda joint velocity limits, rad/s (Franka Control Interface datasheet).
PANDA_VELOCITY_LIMITS_RADPS = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
#: Franka Panda joint acceleration limits, rad/s^2 (Franka Control Interface datasheet).
PANDA_ACCELERATION_LIMITS_RADPS2 = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])

# toppra logs every solve at INFO/DEBUG level; keep it quiet unless the user asks.
logging.getLogger("toppra").setLevel(logging.WARNING)


@dataclass(frozen=True)
class TimedPath:
    """A joint trajectory sampled every ``dt_s``: t (N,), q / qd / qdd (N, dof).

    The first sample is the path's start at rest, the last its end at rest; ``duration_s``
    is ``t[-1]``, a whole number of ``dt_s``.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    dt_s: float

    @property
    def duration_s(self) -> float:
        return float(self.t[-1])

    def __len__(self) -> int:
        return len(self.t)


def _check_limits(name: str, limits, dof: int) -> np.ndarray:
    lim = np.asarray(limits, dtype=np.float64).reshape(-1)
    if lim.shape != (dof,) or not np.all(np.isfinite(lim)) or np.any(lim <= 0):
        raise ValueError(f"{name} must be {dof} positive finite numbers, got {limits!r}")
    return lim


def time_joint_path(waypoints: np.ndarray, velocity_limits_radps, acceleration_limits_radps2,
                    dt_s: float, gridpoints: int | None = None, slow_down: float = 1.0) -> TimedPath:
    """Time a joint path through ``waypoints`` (N, dof), starting and ending at rest.

    The geometric path is a cubic spline through the waypoints, parametrised by cumulative
    joint-space arc length; TOPP-RA finds the fastest timing with |qd| <= velocity limits and
    |qdd| <= acceleration limits at ``gridpoints`` points (piecewise-constant path
    acceleration in between), and the result is sampled every ``dt_s`` (the control period),
    uniformly slowed down where needed so that every sample is within the limits, and by
    ``slow_down`` (>= 1) at least: every speed divided by it, the duration multiplied.
    Repeated waypoints are dropped; a path of one distinct point gives a single sample.
    """
    q = np.asarray(waypoints, dtype=np.float64)
    if q.ndim != 2 or q.shape[0] < 1 or not np.all(np.isfinite(q)):
        raise ValueError(f"waypoints must be a finite (N, dof) array with N >= 1, got shape {q.shape}")
    dof = q.shape[1]
    vmax = _check_limits("velocity_limits_radps", velocity_limits_radps, dof)
    amax = _check_limits("acceleration_limits_radps2", acceleration_limits_radps2, dof)
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f"dt_s must be a positive number, got {dt_s!r}")
    if not (np.isfinite(slow_down) and slow_down >= 1.0):
        raise ValueError(f"slow_down must be a number >= 1, got {slow_down!r}")

    step = np.linalg.norm(np.diff(q, axis=0), axis=1)
    keep = np.concatenate([[True], step > 1e-9])
    q = q[keep]
    if len(q) == 1:
        zero = np.zeros((1, dof))
        return TimedPath(np.zeros(1), q.copy(), zero, zero.copy(), float(dt_s))
    if len(q) == 2:  # a spline needs three points to stay a line with every boundary condition
        q = np.stack([q[0], 0.5 * (q[0] + q[1]), q[1]])
    ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    ss /= ss[-1]

    import toppra
    from toppra import algorithm, constraint

    path = toppra.SplineInterpolator(ss, q)
    n_grid = gridpoints if gridpoints is not None else max(200, 4 * len(q))
    instance = algorithm.TOPPRA(
        [constraint.JointVelocityConstraint(np.stack([-vmax, vmax], axis=1)),
         constraint.JointAccelerationConstraint(np.stack([-amax, amax], axis=1))],
        path, gridpoints=np.linspace(0.0, 1.0, n_grid), parametrizer="ParametrizeConstAccel")
    trajectory = instance.compute_trajectory(0.0, 0.0)
    if trajectory is None:
        raise RuntimeError("toppra found no feasible timing for the joint path")
    # TOPP-RA enforces the limits at its gridpoints; between them a curved path can exceed
    # them slightly. Slowing the whole trajectory down by k scales qd by 1/k and qdd by
    # 1/k^2, so a few rounds of uniform time scaling make every sample feasible.
    stretch = float(slow_down)
    for _ in range(8):
        duration = float(trajectory.duration) * stretch
        n = int(np.ceil(duration / dt_s - 1e-9))
        t = np.arange(n + 1) * dt_s
        s = np.minimum(t, duration) / stretch
        q_t = np.asarray(trajectory(s))
        qd_t = np.asarray(trajectory(s, 1)) / stretch
        qdd_t = np.asarray(trajectory(s, 2)) / stretch**2
        ratio = max(float(np.max(np.abs(qd_t) / vmax)), float(np.sqrt(np.max(np.abs(qdd_t) / amax))))
        if ratio <= 1.0 + 1e-9:
            break
        stretch *= ratio * (1.0 + 1e-6)
    q_t[0], q_t[-1] = q[0], q[-1]
    qd_t[0] = qd_t[-1] = 0.0
    return TimedPath(t, q_t, qd_t, qdd_t, float(dt_s))
