"""How the Panda driver moves its joints: one physics step at a time through the joints' PD
targets (with a velocity feed-forward), and joint paths timed with TOPP-RA (Pham & Pham 2018)
under the Panda's limits, watched for collisions."""

from __future__ import annotations

import numpy as np

from mvp_tasks.arm.contacts import ContactReading
from mvp_tasks.arm.kinematics import DifferentialIK, interpolate_poses
from mvp_tasks.arm.timing import TimedPath, time_joint_path
from mvp_tasks.arm.tuning import (
    BLOCKED_M,
    CONVERGED_RAD,
    N_ARM,
    PATH_STEP_M,
    PATH_STEP_RAD,
    STILL_FINGER_MPS,
    STILL_RADPS,
)


class JointMotion:
    """The motion primitives of :class:`~mvp_tasks.arm.panda.PandaArm`, a mixin over its joints
    (``_joints``, ``_art``), its env, its commanded state (``_q_cmd``, ``_finger_cmd``) and its
    limits and thresholds."""

    # ------------------------------------------------------------------ the physics step

    def _servo(self, q: np.ndarray, qd: np.ndarray, finger_m: float) -> None:
        """Set the PD targets (positions + velocity feed-forward) and step physics once."""
        for joint, qi, vi in zip(self._joints[:N_ARM], q, qd):
            joint.set_drive_target(float(qi))
            joint.set_drive_velocity_target(float(vi))
        for joint in self._joints[N_ARM:]:
            joint.set_drive_target(float(finger_m))
            joint.set_drive_velocity_target(0.0)
        before = self._qpos()
        self._env.step_physics(1)
        self._steps += 1
        # joint speeds from positions: PhysX's joint velocities of fingers pressed on an
        # object read ~0.5 m/s while the fingers do not move
        self._speeds = np.abs(self._qpos() - before) / self._sim_dt
        if self.trace is not None:
            self.trace.append((self.sim_time_s, self.camera_xyz, self.tcp_xyz))
        if self.on_step is not None:
            self.on_step()

    def _contacts(self) -> ContactReading:
        return self._monitor.read(self._env.scene.px.get_contacts(), self._sim_dt)

    def _hold(self, steps: int = 1) -> None:
        for _ in range(steps):
            self._servo(self._q_cmd, np.zeros(N_ARM), self._finger_cmd)

    # ------------------------------------------------------------------ timed motions

    def _time(self, waypoints: np.ndarray, phase: str | None = None, max_tcp_speed_mps: float | None = None
              ) -> TimedPath:
        """TOPP-RA timing of a joint path under the scaled Panda limits, sampled at the physics rate;
        with ``max_tcp_speed_mps``, slowed down uniformly until the TCP moves no faster than that."""
        timed = time_joint_path(waypoints, self.velocity_limits_radps, self.acceleration_limits_radps2,
                                self._sim_dt)
        slow_down = 1.0
        for _ in range(4):  # the speeds scale with 1 / slow_down, up to the resampling at the physics rate
            if max_tcp_speed_mps is None or len(timed) < 2:
                break
            peak = self.peak_tcp_speed_mps(timed)
            if peak <= max_tcp_speed_mps * (1.0 + 1e-4):
                break
            slow_down *= peak / max_tcp_speed_mps * (1.0 + 1e-6)
            timed = time_joint_path(waypoints, self.velocity_limits_radps, self.acceleration_limits_radps2,
                                    self._sim_dt, slow_down=slow_down)
        if phase is not None:
            self.timed_paths[phase] = timed
        return timed

    def peak_tcp_speed_mps(self, timed: TimedPath) -> float:
        """The TCP's highest speed along a timed path (finite differences of its forward kinematics)."""
        xyz = np.array([self._ik_tcp.forward(self._q_full(q))[:3, 3] for q in timed.q])
        return float(np.max(np.linalg.norm(np.diff(xyz, axis=0), axis=1)) / timed.dt_s)

    def _run(self, timed: TimedPath, watch_fixtures: bool = True, stop_on_objects: bool = False,
             require_convergence: bool = True, tolerance_rad: float = CONVERGED_RAD) -> str:
        """Follow a timed joint path, then let it settle; "done", "collision", "contact" or "timeout".

        On a collision (robot vs fixtures over ``collision_force_n``) or, with
        ``stop_on_objects``, a press on an object over ``contact_stop_force_n``, the arm
        stops where it is.
        """
        watch = watch_fixtures or stop_on_objects
        settle_steps = int(round(self.settle_timeout_s / self._sim_dt))
        for k in range(1, len(timed) + settle_steps):
            if k < len(timed):
                self._servo(timed.q[k], timed.qd[k], self._finger_cmd)
            else:
                self._q_cmd = timed.q[-1].copy()
                q = self._qpos()
                if (np.max(np.abs(q[:N_ARM] - self._q_cmd)) < tolerance_rad
                        and np.max(self._speeds[:N_ARM]) < STILL_RADPS):
                    return "done"
                self._hold()
            if watch:
                reading = self._contacts()
                self._peak_fixture_force_n = max(self._peak_fixture_force_n, reading.fixture_force_n)
                if watch_fixtures and reading.fixture_force_n > self.collision_force_n:
                    self._stop_here()
                    self._collided = (reading.fixture_link, reading.fixture_name)
                    return "collision"
                if stop_on_objects and reading.object_force_n > self.contact_stop_force_n:
                    self._stop_here()
                    return "contact"
        self._q_cmd = timed.q[-1].copy()
        return "timeout" if require_convergence else "done"

    def _stop_here(self) -> None:
        self._q_cmd = self._qpos()[:N_ARM].copy()
        self._hold()

    def _move_fingers(self, target_m: float) -> None:
        """Ramp the finger targets to ``target_m``, each finger at half ``gripper_speed_mps``.

        Done once the fingers are still and either the ramp is over or they are blocked (held
        back over ``BLOCKED_M`` by what they close on, where the target jumps to ``target_m``
        at once: when closing, the squeeze); at most the ramp time plus ``settle_timeout_s``.
        """
        rate = 0.5 * self.gripper_speed_mps * self._sim_dt
        ramp_steps = int(np.ceil(abs(target_m - self._finger_cmd) / rate))
        still = 0
        for _ in range(ramp_steps + int(round(self.settle_timeout_s / self._sim_dt))):
            self._finger_cmd += float(np.clip(target_m - self._finger_cmd, -rate, rate))
            self._hold()
            fingers = self._qpos()[N_ARM:]
            still = still + 1 if np.max(self._speeds[N_ARM:]) < STILL_FINGER_MPS else 0
            blocked = np.max(np.abs(fingers - self._finger_cmd)) > BLOCKED_M
            if still >= 3 and (abs(self._finger_cmd - target_m) < 1e-12 or blocked):
                break
        self._finger_cmd = float(target_m)
        self._hold(3)

    def _pregrasp_z(self, tcp_z_m: float, least_z_m: float | None) -> float:
        """The TCP's height at the pre-grasp over a grasp or push whose TCP goes to ``tcp_z_m``:
        ``pregrasp_height_m`` above it, at least ``least_z_m`` (``ExecutableChoice.pregrasp_z_m``)."""
        return max(tcp_z_m + self.pregrasp_height_m, least_z_m or 0.0)

    def _approach(self, timed: TimedPath, finger_m: float) -> str:
        """Follow ``timed`` to a pre-grasp, each finger taking ``finger_m`` before the motion
        (``open_before_approach``) or once it is done; the motion's status (``_run``)."""
        if self.open_before_approach:
            self._move_fingers(finger_m)
        status = self._run(timed)
        if status == "done" and not self.open_before_approach:
            self._move_fingers(finger_m)
        return status

    def _line(self, ik: DifferentialIK, T_goal: np.ndarray) -> np.ndarray | None:
        """Joint waypoints of a straight Cartesian line of ``ik``'s link from the commanded pose."""
        q = self._q_full(self._q_cmd)
        path, result = ik.solve_path(interpolate_poses(ik.forward(q), T_goal, PATH_STEP_M, PATH_STEP_RAD), q)
        return path[:, :N_ARM] if result.converged else None

    def _move_line(self, T_goal: np.ndarray, phase: str, max_tcp_speed_mps: float | None = None,
                   stop_on_objects: bool = False) -> str:
        """A timed straight line of the TCP to ``T_goal`` (no faster than ``max_tcp_speed_mps``; with
        ``stop_on_objects``, stopping where it presses on an object and done without converging):
        "done", "collision", "contact", "timeout" or "unreachable"."""
        waypoints = self._line(self._ik_tcp, T_goal)
        if waypoints is None:
            return "unreachable"
        return self._run(self._time(waypoints, phase, max_tcp_speed_mps), stop_on_objects=stop_on_objects,
                         require_convergence=not stop_on_objects)

    def _back_off_up(self) -> None:
        """Straight up from where the arm stands to the lift height (``lift_height_m``), blind to the
        fixtures: the retreat after an abandoned motion."""
        up = self._ik_tcp.forward(self._q_full(self._q_cmd))
        up[2, 3] = max(self.lift_height_m, up[2, 3])
        waypoints = self._line(self._ik_tcp, up)
        if waypoints is not None:
            self._run(self._time(waypoints, "retreat"), watch_fixtures=False, require_convergence=False)
