"""Differential inverse kinematics of one link of a serial arm, on a pinocchio model.

Damped least squares on the 6-D pose error with the link's Jacobian (Nakamura & Hanafusa
1986; Wampler 1986), plus a null-space pull toward a rest posture so that the redundant
Panda keeps its elbow where it started. Cheap (a few microseconds per iteration) and
deterministic, which is what a 10 Hz Cartesian velocity loop needs.

numpy only: the model is any object with SAPIEN's PinocchioModel methods
``compute_forward_kinematics(q)``, ``get_link_pose(i)`` (``.to_transformation_matrix()``,
pose in the articulation's base frame) and ``compute_single_link_local_jacobian(q, i)``
(6 x n, linear then angular, in the link frame).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def rotation_z(angle_rad: float) -> np.ndarray:
    """3 x 3 rotation about z."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, rad) of a 3 x 3 rotation matrix.

    Written out rather than scipy's ``Rotation.as_rotvec``, which goes through a quaternion:
    its last-bit differences move the IK's solutions, the reach's trajectory and, on one of
    the golden piles, how many attempts it takes (``tests/sim/test_golden.py``).
    """
    cos = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-7:
        return 0.5 * w
    if np.pi - angle < 1e-4:  # near pi, w vanishes: the axis from (R + I) / 2 = k k^T
        B = (R + np.eye(3)) / 2.0
        i = int(np.argmax(np.diag(B)))
        axis = B[:, i] / np.sqrt(max(B[i, i], 1e-12))
        return angle * (axis if axis @ w >= 0 else -axis)
    return angle / (2.0 * np.sin(angle)) * w


def rotation_exp(w: np.ndarray) -> np.ndarray:
    """3 x 3 rotation of a rotation vector (Rodrigues)."""
    angle = float(np.linalg.norm(w))
    if angle < 1e-12:
        return np.eye(3)
    k = np.asarray(w) / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


def pose_error(T_target: np.ndarray, T: np.ndarray) -> np.ndarray:
    """6-vector [position error (m); rotation error (rad)], both in the common frame."""
    return np.concatenate([T_target[:3, 3] - T[:3, 3], rotation_log(T_target[:3, :3] @ T[:3, :3].T)])


def interpolate_poses(T0: np.ndarray, T1: np.ndarray, max_step_m: float, max_step_rad: float) -> list[np.ndarray]:
    """Poses on the straight line from T0 to T1 (geodesic in rotation), T0 excluded, T1 included."""
    dp = T1[:3, 3] - T0[:3, 3]
    w = rotation_log(T1[:3, :3] @ T0[:3, :3].T)
    n = max(1, int(np.ceil(max(np.linalg.norm(dp) / max_step_m, np.linalg.norm(w) / max_step_rad))))
    poses = []
    for i in range(1, n + 1):
        T = np.eye(4)
        T[:3, :3] = rotation_exp(w * i / n) @ T0[:3, :3]
        T[:3, 3] = T0[:3, 3] + dp * i / n
        poses.append(T)
    return poses


@dataclass(frozen=True)
class IKResult:
    """``q``: the solution (or the last iterate); ``converged``; residual errors; ``reason``."""

    q: np.ndarray
    converged: bool
    position_error_m: float
    rotation_error_rad: float
    reason: str = "ok"


class DifferentialIK:
    """Pose IK of link ``link_index`` over the first ``n_active`` joints, in the world frame.

    ``base_to_world``: 4 x 4 pose of the articulation's base; ``q_lower``/``q_upper``: the
    active joints' limits (kept ``limit_margin_rad`` inside); ``q_rest``: the posture the
    null space is pulled toward.
    """

    def __init__(self, model, link_index: int, n_active: int, q_lower: np.ndarray, q_upper: np.ndarray,
                 base_to_world: np.ndarray, q_rest: np.ndarray, damping: float = 1e-3,
                 null_space_gain: float = 0.2, limit_margin_rad: float = 1e-3,
                 position_tolerance_m: float = 1e-4, rotation_tolerance_rad: float = 1e-3):
        self.model = model
        self.link_index = int(link_index)
        self.n_active = int(n_active)
        self.lower = np.asarray(q_lower, dtype=np.float64)[:n_active] + limit_margin_rad
        self.upper = np.asarray(q_upper, dtype=np.float64)[:n_active] - limit_margin_rad
        self.base_to_world = np.asarray(base_to_world, dtype=np.float64)
        self.q_rest = np.asarray(q_rest, dtype=np.float64)[:n_active]
        self.damping = damping
        self.null_space_gain = null_space_gain
        self.position_tolerance_m = position_tolerance_m
        self.rotation_tolerance_rad = rotation_tolerance_rad

    def forward(self, q_full: np.ndarray) -> np.ndarray:
        """World pose (4 x 4) of the link at joint positions ``q_full`` (all joints)."""
        self.model.compute_forward_kinematics(np.asarray(q_full, dtype=np.float64))
        return self.base_to_world @ self.model.get_link_pose(self.link_index).to_transformation_matrix()

    def jacobian(self, q_full: np.ndarray, T: np.ndarray) -> np.ndarray:
        """6 x n_active world-frame Jacobian (linear velocity of the link origin; angular)."""
        J_local = self.model.compute_single_link_local_jacobian(np.asarray(q_full, dtype=np.float64),
                                                                self.link_index)[:, :self.n_active]
        R = T[:3, :3]
        return np.vstack([R @ J_local[:3], R @ J_local[3:]])

    def solve(self, T_target: np.ndarray, q_seed: np.ndarray, max_iterations: int = 50,
              max_step_rad: float = 0.2) -> IKResult:
        """Iterate damped least-squares steps from ``q_seed`` (all joints) toward ``T_target``."""
        q = np.array(q_seed, dtype=np.float64)
        n = self.n_active
        err = np.full(6, np.inf)
        for _ in range(max_iterations):
            T = self.forward(q)
            err = pose_error(T_target, T)
            if (np.linalg.norm(err[:3]) <= self.position_tolerance_m
                    and np.linalg.norm(err[3:]) <= self.rotation_tolerance_rad):
                return IKResult(q, True, float(np.linalg.norm(err[:3])), float(np.linalg.norm(err[3:])))
            J = self.jacobian(q, T)
            JJt = J @ J.T + self.damping**2 * np.eye(6)
            J_pinv = J.T @ np.linalg.solve(JJt, np.eye(6))
            dq = J_pinv @ err + (np.eye(n) - J_pinv @ J) @ (self.null_space_gain * (self.q_rest - q[:n]))
            largest = np.max(np.abs(dq))
            if largest > max_step_rad:
                dq *= max_step_rad / largest
            q[:n] = np.clip(q[:n] + dq, self.lower, self.upper)
        T = self.forward(q)
        err = pose_error(T_target, T)
        ok = (np.linalg.norm(err[:3]) <= self.position_tolerance_m
              and np.linalg.norm(err[3:]) <= self.rotation_tolerance_rad)
        at_limit = bool(np.any(q[:n] <= self.lower + 1e-9) or np.any(q[:n] >= self.upper - 1e-9))
        reason = "ok" if ok else ("joint_limit" if at_limit else "no_convergence")
        return IKResult(q, bool(ok), float(np.linalg.norm(err[:3])), float(np.linalg.norm(err[3:])), reason)

    def solve_path(self, poses: list[np.ndarray], q_seed: np.ndarray, max_joint_step_rad: float = 0.25
                   ) -> tuple[np.ndarray, IKResult]:
        """Joint waypoints (len(poses) + 1, all joints) following ``poses`` from ``q_seed``.

        Each pose is solved from the previous solution, so the path is continuous; it stops at
        the first pose that does not converge or needs a joint jump over ``max_joint_step_rad``,
        and returns the waypoints so far with that pose's result.
        """
        q = np.array(q_seed, dtype=np.float64)
        path = [q.copy()]
        result = IKResult(q, True, 0.0, 0.0)
        for T in poses:
            result = self.solve(T, q)
            if not result.converged:
                return np.array(path), result
            if np.max(np.abs(result.q[:self.n_active] - q[:self.n_active])) > max_joint_step_rad:
                return np.array(path), IKResult(result.q, False, result.position_error_m,
                                                result.rotation_error_rad, "joint_jump")
            q = result.q
            path.append(q.copy())
        return np.array(path), result
