"""A push with the closed fingertips (``arm.push_planning`` chooses it): above the object, close,
down until the fingertips press on it, drag along the floor, back up. Every motion is timed
with TOPP-RA under the same limits as a grasp's, the drag at ``push_speed_mps``, and watched for
the walls and floor as a grasp is. A mixin of ``arm.panda.PandaArm``."""

from __future__ import annotations

import numpy as np

from mvp_tasks.arm.push_planning import choose_push
from mvp_tasks.datatypes import HeightField, PushChoice, PushOutcome

#: The fingers' opening while pushing: closed.
PUSH_OPENING_M = 0.0


class Pushing:
    """``choose_push`` and ``push`` (see ``PandaArm``)."""

    def choose_push(self, surface: HeightField, xy, distance_m: float) -> PushChoice | None:
        """The push that frees the object whose observed top is at ``xy`` (``push_planning.choose_push``
        with this arm's hand, press depth and clearances), or None when the hand clears none."""
        return choose_push(self.hand_shape, surface, xy, distance_m, self.push_press_m, PUSH_OPENING_M,
                           self.min_tcp_height_m, self.wall_clearance_m)

    def push(self, choice: PushChoice) -> PushOutcome:
        """Above ``choice.start_xy`` at the pre-grasp height (at least ``choice.pregrasp_z_m``),
        close, down (stopping where the fingertips press on an object), drag ``choice.distance_m``
        ``push_press_m`` lower than that (or at ``choice.tcp_z_m``, which lies that far into the
        observed top), then straight up to the lift height; never raises for a failure. ``touched``:
        the descent stopped on an object or ended with a finger on one."""
        self._bind()
        self._peak_fixture_force_n, self._collided = 0.0, ("", "")
        self.timed_paths = {}
        T_push = np.eye(4)
        T_push[:3, :3] = self.tcp_rotation(choice.yaw_rad)
        T_push[:3, 3] = [*choice.start_xy, choice.tcp_z_m]
        T_pre = T_push.copy()
        T_pre[2, 3] = self._pregrasp_z(T_pre[2, 3], choice.pregrasp_z_m)
        to_pre = self._line(self._ik_tcp, T_pre)
        if to_pre is None:
            return self._push_outcome("unreachable", "no IK path to above the push")
        try:
            timed_pre = self._time(to_pre, "pregrasp", self.approach_speed_mps)
        except RuntimeError as error:
            return self._push_outcome("unreachable", str(error))
        if (status := self._approach(timed_pre, PUSH_OPENING_M)) != "done":
            return self._push_outcome(status, f"{status} on the way above the push", back_off=True)
        status = self._push_line(T_push, "push_descent", stop_on_objects=True)
        if status in ("collision", "unreachable"):
            return self._push_outcome(status, f"{status} in the descent", back_off=True)
        on_fingers = self._contacts()
        touched = status == "contact" or bool(on_fingers.left_objects | on_fingers.right_objects)
        T_drag = self._ik_tcp.forward(self._q_full(self._q_cmd))
        T_drag[:2, 3] = choice.end_xy
        T_drag[2, 3] = min(T_drag[2, 3] - self.push_press_m, T_push[2, 3]) if status == "contact" else T_push[2, 3]
        T_drag[:3, :3] = T_push[:3, :3]
        status = self._push_line(T_drag, "push", max_tcp_speed_mps=self.push_speed_mps)
        notes = [] if touched else ["the fingertips met nothing on the way down"]
        if status == "timeout":  # held back by what it drags: the push ends where it could
            status = "done"
            notes.append("the drag ended short of its goal")
        if status != "done":
            notes.append(f"{status} in the drag")
        return self._push_outcome(status, "; ".join(notes), back_off=True, touched=touched)

    def _push_line(self, T_goal: np.ndarray, phase: str, stop_on_objects: bool = False,
                   max_tcp_speed_mps: float | None = None) -> str:
        """``_move_line`` at ``max_tcp_speed_mps`` (default: the approach speed); "unreachable" also
        when TOPP-RA finds no timing."""
        try:
            return self._move_line(T_goal, phase, max_tcp_speed_mps or self.approach_speed_mps, stop_on_objects)
        except RuntimeError:
            return "unreachable"

    def _push_outcome(self, status: str, detail: str = "", back_off: bool = False, touched: bool = False
                      ) -> PushOutcome:
        ended_s = self.sim_time_s
        link, fixture = self._collided if status == "collision" else ("", "")
        if back_off:
            self._back_off_up()
        return PushOutcome(status, ended_s, self.sim_time_s - ended_s, touched=touched, detail=detail,
                           peak_fixture_force_n=self._peak_fixture_force_n, struck_link=link, struck_fixture=fixture)
