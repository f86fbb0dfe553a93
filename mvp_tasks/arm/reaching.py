"""Reaching (Morrison et al. 2019, Sec. V): the wrist camera starts ``z_max_m`` above the bin,
pointing straight down, and follows a commanded Cartesian velocity at 10 Hz, one differential-IK
solve per step, while the wrist may turn toward the best grasp. A mixin of ``arm.panda.PandaArm``,
whose driver (state, physics step, timed motions) it uses.
"""

from __future__ import annotations

import numpy as np

from mvp_tasks.arm.kinematics import interpolate_poses, rotation_z
from mvp_tasks.arm.tuning import N_ARM, PATH_STEP_M, PATH_STEP_RAD, START_CONVERGED_RAD
from mvp_tasks.datatypes import FollowResult
from mvp_tasks.tasks.robot import HOME_QPOS


class Reaching:
    """``move_to_start``, ``follow`` and the wrist's yaw toward a grasp (see ``PandaArm``)."""

    @property
    def hand_yaw_rad(self) -> float:
        """The finger axis's angle about world z now, in the ``tcp_rotation`` convention, [0, pi)."""
        self._bind()
        y_axis = self._ik_tcp.forward(self._q_full(self._q_cmd))[:3, 1]
        return float(np.mod(np.arctan2(y_axis[1], y_axis[0]), np.pi))

    def yaw_rate_toward(self, angle_rad: float, gain_per_s: float = 1.0, max_radps: float = 0.5) -> float:
        """The camera yaw rate (rad/s, for ``follow``) that turns the fingers toward a grasp at
        ``angle_rad``: ``gain_per_s`` x the error, wrapped to [-pi/2, pi/2) (the gripper is
        symmetric), at most ``max_radps`` either way (faster, the wrist's joints exceed their
        scaled speed limits within a 10 Hz step). Turning the camera by +t about the vertical
        turns the fingers by +t."""
        error = float(np.mod(angle_rad - self.hand_yaw_rad + np.pi / 2, np.pi) - np.pi / 2)
        return float(np.clip(gain_per_s * error, -max_radps, max_radps))

    def move_to_start(self, camera_xyz=None) -> None:
        """Put the camera above the bin pointing straight down, then restart the clock at 0.

        Without ``camera_xyz`` the start is (``start_xy_m`` + the seeded ``start_jitter`` draw,
        ``z_max_m``), inside the workspace. The arm gets there along a timed path (from
        the drop bin after a pick), which is not counted on the clock.
        """
        self._bind()
        if camera_xyz is None:
            if self.start_jitter == "normal":
                offset = self._rng.normal(0.0, self.start_jitter_m, size=2)
            else:
                offset = self._rng.uniform(-self.start_jitter_m, self.start_jitter_m, size=2)
            half = self.workspace_half_xy_m
            xy = np.clip(self.start_xy_m + offset, -half, half)
            target_xyz = np.array([xy[0], xy[1], self.z_max_m])
        else:
            target_xyz = np.asarray(camera_xyz, dtype=np.float64).reshape(3)
        T = np.eye(4)
        T[:3, :3] = self._home_camera_rotation
        T[:3, 3] = target_xyz
        q_now = self._qpos()
        self._q_cmd = q_now[:N_ARM].copy()  # start from where the arm is (after a reset, a pick)
        goal = self._ik_camera.solve(T, np.concatenate([HOME_QPOS, q_now[N_ARM:]]), max_iterations=200)
        if not goal.converged:
            raise ValueError(f"move_to_start: camera_xyz={target_xyz.tolist()} is out of the arm's reach "
                             f"({goal.reason})")
        start = self._ik_camera.forward(self._q_full(self._q_cmd))
        path, result = self._ik_camera.solve_path(
            interpolate_poses(start, T, PATH_STEP_M, PATH_STEP_RAD), self._q_full(self._q_cmd))
        waypoints = path[:, :N_ARM] if result.converged else np.stack([self._q_cmd, goal.q[:N_ARM]])
        self._finger_cmd = self._finger_limits[0, 1]  # fully open while reaching
        self._run(self._time(waypoints), watch_fixtures=False, tolerance_rad=START_CONVERGED_RAD)
        self._steps = 0
        self._camera_ref = T

    def follow(self, velocity_xyz_mps, yaw_rate_radps: float = 0.0, dt_s: float | None = None) -> FollowResult:
        """Move the camera at ``velocity_xyz_mps`` (world, m/s) for ``dt_s`` (default the 10 Hz period).

        The camera keeps pointing straight down and turns about the vertical at
        ``yaw_rate_radps``; its commanded position is clipped to the workspace (heights
        [``z_min_m``, ``z_max_m``]). The clock advances by exactly ``dt_s``. When IK cannot
        follow (no solution, a joint limit, joint speeds over the limits) the arm holds still
        for the step and the result says why; it never jumps.
        """
        self._bind()
        dt_s = self.control_period_s if dt_s is None else float(dt_s)
        n = int(round(dt_s / self._sim_dt))
        if n < 1 or abs(n * self._sim_dt - dt_s) > 1e-9:
            raise ValueError(f"follow: dt_s must be a positive multiple of the physics step "
                             f"{self._sim_dt} s, got {dt_s}")
        v = np.asarray(velocity_xyz_mps, dtype=np.float64).reshape(3)
        if not np.all(np.isfinite(v)) or not np.isfinite(yaw_rate_radps):
            raise ValueError(f"follow: velocity_xyz_mps and yaw_rate_radps must be finite, got {v} and "
                             f"{yaw_rate_radps}")
        target = self._camera_ref.copy()
        wanted = target[:3, 3] + v * dt_s
        lo = np.array([-self.workspace_half_xy_m, -self.workspace_half_xy_m, self.z_min_m])
        hi = np.array([self.workspace_half_xy_m, self.workspace_half_xy_m, self.z_max_m])
        target[:3, 3] = np.clip(wanted, lo, hi)
        clipped = bool(np.any(np.abs(target[:3, 3] - wanted) > 1e-12))
        target[:3, :3] = rotation_z(yaw_rate_radps * dt_s) @ target[:3, :3]
        result = self._ik_camera.solve(target, self._q_full(self._q_cmd), max_iterations=20)
        dq = result.q[:N_ARM] - self._q_cmd
        reason = result.reason
        if result.converged and np.any(np.abs(dq) > self.velocity_limits_radps * dt_s):
            reason = "velocity_limit"
        if reason != "ok":
            self._hold(n)
            return FollowResult(False, reason, self._camera_ref[:3, 3].copy(), clipped)
        q0, qd = self._q_cmd.copy(), dq / dt_s
        for i in range(1, n + 1):
            self._servo(q0 + dq * (i / n), qd, self._finger_cmd)
        self._q_cmd = result.q[:N_ARM].copy()
        self._camera_ref = target
        return FollowResult(True, "ok", target[:3, 3].copy(), clipped)
