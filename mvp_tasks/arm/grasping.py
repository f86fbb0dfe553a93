"""Grasp execution (Morrison et al. 2019, Sec. V): pre-grasp above the grasp with the fingers'
yaw aligned, open, the final descent along a straight-line joint path timed with TOPP-RA (Pham &
Pham 2018), close, lift, transport to the drop bin, release; the hand's clearance decides which
ranked grasp is executable (``arm.clearance``). A mixin of ``arm.panda.PandaArm``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

import numpy as np

from mvp_tasks.arm.clearance import choose_executable, yaw_options
from mvp_tasks.arm.kinematics import interpolate_poses, rotation_z
from mvp_tasks.arm.tuning import N_ARM, PATH_STEP_M, PATH_STEP_RAD
from mvp_tasks.datatypes import ExecutableChoice, ExecutionRule, Grasp, GraspOutcome, HeightField

#: Physics steps the hand waits at the top of its retreat from the drop bin before the delivery is judged.
RETREAT_SETTLE_STEPS = 25
#: A motion that times out names the object a link presses on at least this hard (what blocked it).
TIMEOUT_PRESS_N = 1.0


class Grasping:
    """``choose_grasp`` and ``execute_grasp`` (see ``PandaArm``)."""

    @staticmethod
    def tcp_rotation(angle_rad: float) -> np.ndarray:
        """TCP orientation pointing straight down with the finger axis (TCP y) at ``angle_rad`` about world z.

        The TCP's z (approach) is world -z, so its y axis is (cos a, sin a, 0) and x = y x z.
        Seen from above, turning the hand's joint 7 by +t turns the fingers by -t: the
        TCP's z points down, the opposite of the naive sign.
        """
        c, s = np.cos(angle_rad), np.sin(angle_rad)
        y = np.array([c, s, 0.0])
        z = np.array([0.0, 0.0, -1.0])
        return np.stack([np.cross(y, z), y, z], axis=1)

    def _plan(self, choice: ExecutableChoice):
        """Joint paths to the pre-grasp (``pregrasp_height_m`` over the grasp, at least
        ``choice.pregrasp_z_m``) and down to the grasp, or None when no yaw is reachable.

        Of the choice's yaws it keeps the one that needs the least raise, then the shorter motion;
        IK keeps joint 7 inside its limits, so at least one of them usually fits. Returns
        (pre-grasp waypoints, descent waypoints, grasp pose, metres raised).
        """
        best = None
        for option in choice.yaws:
            T_grasp = np.eye(4)
            T_grasp[:3, :3] = self.tcp_rotation(option.yaw_rad)
            T_grasp[:3, 3] = choice.tcp_xyz
            T_grasp[2, 3] += option.raised_m
            T_pre = T_grasp.copy()
            T_pre[2, 3] = self._pregrasp_z(T_pre[2, 3], choice.pregrasp_z_m)
            q0 = self._q_full(self._q_cmd)
            to_pre, r1 = self._ik_tcp.solve_path(
                interpolate_poses(self._ik_tcp.forward(q0), T_pre, PATH_STEP_M, PATH_STEP_RAD), q0)
            if not r1.converged:
                continue
            down, r2 = self._ik_tcp.solve_path(
                interpolate_poses(T_pre, T_grasp, PATH_STEP_M, PATH_STEP_RAD), to_pre[-1])
            if not r2.converged:
                continue
            cost = (round(option.raised_m, 4), float(np.sum(np.abs(np.diff(to_pre[:, :N_ARM], axis=0)))))
            if best is None or cost < best[0]:
                best = (cost, to_pre[:, :N_ARM], down[:, :N_ARM], T_grasp, option.raised_m)
        return None if best is None else best[1:]

    def choose_grasp(self, candidates: Iterable[Grasp], surface: HeightField, grasp_depth_m: float,
                     min_grip_depth_m: float) -> ExecutableChoice | None:
        """The first of ``candidates`` (best first) whose hand clears ``surface`` while the fingers
        still reach ``min_grip_depth_m`` below the grasp's surface, asked to go ``grasp_depth_m``
        below it, opened to its width + ``grasp_width_margin_m`` or, failing that, wider by
        ``opening_fallback`` (:func:`~mvp_tasks.arm.clearance.choose_executable`); the first one outright without
        ``avoid_walls``. None without candidates."""
        if not self.avoid_walls:
            best = next(iter(candidates), None)
            if best is None:
                return None
            asked = replace(best, center_xyz=best.center_xyz - np.array([0.0, 0.0, grasp_depth_m]))
            return replace(self.as_choice(asked, surface), grasp=best)
        return choose_executable(candidates, self.hand_shape, surface, self.execution_rule(grasp_depth_m,
                                                                                          min_grip_depth_m))

    def execution_rule(self, grasp_depth_m: float, min_grip_depth_m: float) -> ExecutionRule:
        """The rule :meth:`choose_grasp` decides by, with this arm's opening, floor and clearance
        settings (the ground truth's labels use the same one)."""
        return ExecutionRule(grasp_depth_m, min_grip_depth_m, self.grasp_width_margin_m, self.max_opening_m,
                             self.min_tcp_height_m, self.wall_clearance_m, self.surface_parts, -self.surface_give_m,
                             self.opening_fallback)

    def as_choice(self, grasp: Grasp, surface: HeightField | None = None, yaw_rad: float | None = None
                  ) -> ExecutableChoice:
        """``grasp`` as it is, its centre the TCP's target: opened to ``opening_for(grasp)``, at both
        yaws (or ``yaw_rad``, ``angle_rad`` or ``angle_rad + pi``), each raised to clear ``surface``
        (default: the walls and floor) with ``avoid_walls``, else to ``min_tcp_height_m`` only."""
        opening = self.opening_for(grasp)
        field = (self.height_field() if surface is None else surface) if self.avoid_walls else None
        yaws = yaw_options(self.hand_shape, field, grasp.center_xyz, grasp.center_xyz[2], grasp.angle_rad, opening,
                           self.min_tcp_height_m, self.wall_clearance_m, self.surface_parts, -self.surface_give_m)
        if yaw_rad is not None:
            if abs(np.sin(yaw_rad - grasp.angle_rad)) > 1e-6:
                raise ValueError(f"execute_grasp: yaw_rad must be the grasp's angle {grasp.angle_rad} or that + pi, "
                                 f"got {yaw_rad}")
            yaws = (min(yaws, key=lambda option: abs(np.sin((option.yaw_rad - yaw_rad) / 2))),)
        return ExecutableChoice(grasp, 0, grasp.center_xyz, opening, yaws, True)

    def opening_for(self, grasp: Grasp) -> float:
        """The finger opening for ``grasp``: its width plus ``grasp_width_margin_m``, at most ``max_opening_m``."""
        return min(grasp.width_m + self.grasp_width_margin_m, self.max_opening_m)

    def execute_grasp(self, grasp: Grasp, surface: HeightField | None = None, yaw_rad: float | None = None
                      ) -> GraspOutcome:
        """Execute ``grasp`` as it is (``as_choice``): its centre is where the TCP goes."""
        return self.execute(self.as_choice(grasp, surface, yaw_rad))

    def execute(self, choice: ExecutableChoice) -> GraspOutcome:
        """Pre-grasp, open, timed descent, close, lift, transport, release and (with
        ``retreat_after_release``) the retreat straight up; never raises for a failure.

        The choice is executed as it is: the TCP (fingertip centre, link ``panda_hand_tcp``) goes
        to ``choice.tcp_xyz`` raised by its yaw's ``raised_m``, the fingers open to
        ``choice.opening_m``, the finger-closing axis at that yaw. See ``GraspOutcome`` for the
        reasons and the times.
        """
        self._bind()
        env = self._env
        self._peak_fixture_force_n, self._collided, self._raised_m = 0.0, ("", ""), 0.0
        self.timed_paths = {}
        plan = self._plan(choice)
        if plan is None:
            return self._outcome("unreachable", detail="no IK path to the pre-grasp or the grasp", phase="plan")
        to_pre, down, T_grasp, self._raised_m = plan
        try:
            timed_pre = self._time(to_pre, "pregrasp", self.approach_speed_mps)
            timed_down = self._time(down, "descent")
        except RuntimeError as error:  # toppra found no timing: no way there
            return self._outcome("unreachable", detail=str(error), phase="plan")

        status = self._approach(timed_pre, choice.opening_m / 2)
        if status != "done":
            return self._abandon(status, "pregrasp")
        status = self._run(timed_down, stop_on_objects=True, require_convergence=False)
        if status == "collision":
            return self._abandon(status, "descent")
        finger_angle = self.finger_angle_rad  # measured while the fingers are still open
        self._move_fingers(-self.squeeze_m)
        closed_s, opening = self.sim_time_s, self.opening_m
        pinched = self._contacts().pinched_objects
        held = min(pinched) if pinched and opening > 1e-3 else None
        closed = dict(opening_m=opening, finger_angle_rad=finger_angle)

        lift = self._ik_tcp.forward(self._q_full(self._q_cmd))
        lift[2, 3] = max(self.lift_height_m, lift[2, 3])
        status = self._move_line(lift, "lift")
        if held is None:
            return self._outcome("missed", closed_s, "nothing between the fingers", phase="close", **closed)
        if status != "done":
            return self._outcome(status, closed_s, f"{status} in the lift", phase="lift", object_index=held, **closed)
        status = self._transport(lift, np.asarray(env.DROP_BIN_CENTER_XY, dtype=np.float64))
        if status != "done":
            return self._outcome(status, closed_s, f"{status} in the transport", phase="transport",
                                 object_index=held, **closed)
        over_drop_bin = self._ik_tcp.forward(self._q_full(self._q_cmd))
        if over_drop_bin[2, 3] > self.release_height_m:
            over_drop_bin[2, 3] = self.release_height_m
            if self._move_line(over_drop_bin, "lower") == "collision":
                return self._outcome("collision", closed_s, "collision lowering into the drop bin", phase="release",
                                     object_index=held, **closed)
        reason, detail, phase = self.release(held)
        return self._outcome(reason, closed_s, detail, phase=phase, object_index=held, **closed)

    def release(self, held: int) -> tuple[str, str, str]:
        """Open the fingers where the hand stands (over the drop bin), wait until object ``held``
        rests in the drop bin (at most ``settle_timeout_s``), retreat straight up with
        ``retreat_after_release``, and judge the delivery: (reason, detail, phase). ``stuck`` when
        the object still touches a finger, ``success`` when it lies in the drop bin, else ``dropped``."""
        env = self._env
        still_held = held in self._contacts().pinched_objects
        self._move_fingers(self._finger_limits[0, 1])
        for _ in range(int(round(self.settle_timeout_s / self._sim_dt)) // 5):
            if env.is_in_drop_bin(held) and self._object_resting(held):
                break
            self._hold(5)
        if self.retreat_after_release:  # what the fingers still hold goes up with them; what rests stays
            self._back_off_up()
            self._hold(RETREAT_SETTLE_STEPS)
        on_fingers = self._contacts()
        if held in on_fingers.left_objects | on_fingers.right_objects:  # a ring round a finger, say
            return "stuck", "it stayed on the fingers after they opened", "release"
        if env.is_in_drop_bin(held):
            return "success", "", "release"
        detail = "it is not in the drop bin: " + ("it left the drop bin after the release" if still_held
                                                  else "it slipped out before the release")
        return "dropped", detail, "release" if still_held else "transport"

    def _outcome(self, reason: str, closed_s: float | None = None, detail: str = "", phase: str = "",
                 **fields) -> GraspOutcome:
        closed_s = self.sim_time_s if closed_s is None else closed_s
        if self._raised_m > 0:
            detail = f"{detail}; " * bool(detail) + f"raised {self._raised_m * 100:.1f} cm to clear the bin"
        link, fixture = self._collided if reason == "collision" else ("", "")
        return GraspOutcome(reason, closed_s, self.sim_time_s - closed_s, depth_raised_m=self._raised_m,
                            peak_fixture_force_n=self._peak_fixture_force_n, detail=detail, phase=phase,
                            struck_link=link, struck_fixture=fixture, **fields)

    def _transport(self, T_from: np.ndarray, xy: np.ndarray) -> str:
        """A timed straight line of the TCP over ``xy`` at the same height.

        The hand turns with the arm's base (joint 1) so that joint 7 need not make up for it and
        run into its limit; if that is out of reach, the hand keeps its yaw.
        """
        base = self._ik_tcp.base_to_world[:2, 3]
        turn = np.arctan2(*(xy - base)[::-1]) - np.arctan2(*(T_from[:2, 3] - base)[::-1])
        status = "unreachable"
        for yaw in (turn, 0.0):
            T = T_from.copy()
            T[:2, 3] = xy
            T[:3, :3] = rotation_z(yaw) @ T_from[:3, :3]
            status = self._move_line(T, "transport")
            if status != "unreachable":
                break
        return status

    def _object_resting(self, index: int) -> bool:
        velocity = self._env.objects[index].linear_velocity[0].cpu().numpy()
        return bool(np.linalg.norm(velocity) < 0.02)

    def _abandon(self, status: str, phase: str) -> GraspOutcome:
        """End the attempt after a collision or a timeout in ``phase`` where it stands, then back off straight up."""
        stopped_s = self.sim_time_s
        link = self._collided[0] if status == "collision" else ""
        detail = f"{status} in the {phase}" + (f" ({link})" if link else "")
        pressing = self._contacts()
        if status == "timeout" and pressing.object_index is not None and pressing.object_force_n >= TIMEOUT_PRESS_N:
            detail += (f" ({pressing.object_link} pressing on {self._env.object_name(pressing.object_index)}, "
                       f"{pressing.object_force_n:.0f} N)")
        self._back_off_up()
        return self._outcome(status, stopped_s, detail, phase=phase)
