"""How a grip held or was lost: the object in the hand's frame after every physics step.

``GripTrace`` (set as ``PandaArm.on_step``) records, after every physics step, the TCP's pose,
one object's pose and the fingers' contacts on that object; ``grip_summary`` turns a trace and
the step at which the fingers had closed into the figures a grasp trial reports: how the fingers
met the object (contacts per finger, where along the fingers, the force), how far it slipped
and turned in the hand before it was lost, when it was lost and how hard the hand was
accelerating then. ``grip_summary`` and the helpers are numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: The object counts as out of the grip once both fingers have not touched it for this many steps.
LOST_AFTER_STEPS = 5
#: Accelerations are averaged over this many steps (finite differences of the TCP's positions).
ACCELERATION_WINDOW_STEPS = 5


@dataclass
class GripTrace:
    """Per physics step: time, the arm's motion (the phase of its last timed path: "descent" until
    the lift starts, so the close too), TCP pose (4, 4), the object's pose (4, 4), and the
    contacts on it of the left and right finger (count, summed force in N, and the contacts'
    depth along the TCP's approach axis, min and max, m: 0 at the TCP, positive towards the
    fingertips)."""

    env: object
    arm: object
    object_index: int
    t_s: list = field(default_factory=list)
    phase: list = field(default_factory=list)
    tcp: list = field(default_factory=list)
    obj: list = field(default_factory=list)
    contacts: list = field(default_factory=list)

    def __post_init__(self) -> None:
        self._fingers = self.arm.finger_entity_names
        self._object = self.env.objects[self.object_index]._objs[0].name
        self._dt = 1.0 / self.env.sim_freq

    def __call__(self) -> None:
        tcp = self.arm.tcp_pose
        self.t_s.append(self.arm.sim_time_s)
        self.phase.append(next(reversed(self.arm.timed_paths), ""))
        self.tcp.append(tcp)
        self.obj.append(np.asarray(self.env.objects[self.object_index].pose.sp.to_transformation_matrix(),
                                   dtype=np.float64))
        row = np.zeros((2, 4))
        row[:, 2], row[:, 3] = np.inf, -np.inf
        for contact in self.env.scene.px.get_contacts():
            names = (contact.bodies[0].entity.name, contact.bodies[1].entity.name)
            if self._object not in names:
                continue
            other = names[1] if names[0] == self._object else names[0]
            if other not in self._fingers:
                continue
            side = self._fingers.index(other)
            for point in contact.points:
                force = float(np.linalg.norm(point.impulse)) / self._dt
                if force <= 0.0:
                    continue
                depth = float((np.asarray(point.position) - tcp[:3, 3]) @ tcp[:3, 2])
                row[side, 0] += 1
                row[side, 1] += force
                row[side, 2] = min(row[side, 2], depth)
                row[side, 3] = max(row[side, 3], depth)
        self.contacts.append(row)

    def arrays(self) -> dict[str, np.ndarray]:
        """The trace as arrays: ``t_s`` and ``phase`` (N,), ``tcp`` and ``obj`` (N, 4, 4),
        ``contacts`` (N, 2, 4)."""
        return {"t_s": np.asarray(self.t_s), "phase": np.asarray(self.phase, dtype=str),
                "tcp": np.asarray(self.tcp).reshape(-1, 4, 4),
                "obj": np.asarray(self.obj).reshape(-1, 4, 4), "contacts": np.asarray(self.contacts).reshape(-1, 2, 4)}


def relative_motion(tcp: np.ndarray, obj: np.ndarray, start: int) -> tuple[np.ndarray, np.ndarray]:
    """How far the object moved in the TCP's frame since step ``start``: (N,) metres of its origin
    and (N,) degrees of turn."""
    rel = np.linalg.inv(tcp) @ obj
    shift = np.linalg.norm(rel[:, :3, 3] - rel[start, :3, 3], axis=1)
    turn = np.einsum("ji,njk->nik", rel[start, :3, :3], rel[:, :3, :3])
    cos = np.clip((np.trace(turn, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    return shift, np.degrees(np.arccos(cos))


def tcp_acceleration(t_s: np.ndarray, tcp: np.ndarray, window: int = ACCELERATION_WINDOW_STEPS) -> np.ndarray:
    """(N,) the TCP's acceleration magnitude, m/s^2: second differences of its position, averaged
    over ``window`` steps (0 at the ends)."""
    out = np.zeros(len(t_s))
    if len(t_s) < 3:
        return out
    dt = float(np.median(np.diff(t_s)))
    p = tcp[:, :3, 3]
    a = (p[2:] - 2.0 * p[1:-1] + p[:-2]) / dt ** 2
    if window > 1 and len(a) >= window:
        kernel = np.ones(window) / window
        a = np.stack([np.convolve(a[:, k], kernel, mode="same") for k in range(3)], axis=1)
    out[1:-1] = np.linalg.norm(a, axis=1)
    return out


def lost_step(contacts: np.ndarray, start: int, after: int = LOST_AFTER_STEPS) -> int | None:
    """The first step after ``start`` of the first ``after`` steps in a row in which the object
    does not touch both fingers (a finger has let go), or None if it held to the end."""
    both = (contacts[:, 0, 0] > 0) & (contacts[:, 1, 0] > 0)
    run = 0
    for k in range(start + 1, len(both)):
        run = 0 if both[k] else run + 1
        if run >= after:
            return k - after + 1
    return None


def grip_summary(trace: dict[str, np.ndarray], closed_step: int) -> dict:
    """The figures of a trace (``GripTrace.arrays()``) whose fingers had closed at ``closed_step``.

    ``at_close``: contacts per finger, their force, and the span along the fingers they lie in
    (depth below the TCP, m); ``lost_after_s``: seconds from the close to the step at which a
    finger let go (None: held to the end of the trace); ``slip_m`` and ``turn_deg``: how far
    the object had moved in the hand's frame just before (or at the end); ``accel_at_loss_mps2``
    and ``peak_accel_mps2``: the TCP's acceleration around the loss and its peak while holding;
    ``lost_in``: the arm's motion then ("descent" is still the close).
    """
    t, tcp, obj, contacts = trace["t_s"], trace["tcp"], trace["obj"], trace["contacts"]
    closed_step = int(np.clip(closed_step, 0, len(t) - 1))
    c = contacts[closed_step]
    span = [float(np.min(c[:, 2])), float(np.max(c[:, 3]))] if np.all(c[:, 0] > 0) else None
    lost = lost_step(contacts, closed_step)
    end = len(t) - 1 if lost is None else lost
    before = max(closed_step, end - 1)
    shift, turn = relative_motion(tcp, obj, closed_step)
    accel = tcp_acceleration(t, tcp)
    holding = accel[closed_step:end + 1]
    around = accel[max(closed_step, end - ACCELERATION_WINDOW_STEPS):end + 1]
    return {
        "at_close": {"contacts": [int(c[0, 0]), int(c[1, 0])], "force_n": [round(float(c[0, 1]), 1),
                                                                            round(float(c[1, 1]), 1)],
                     "depth_span_m": None if span is None else [round(v, 4) for v in span]},
        "lost_after_s": None if lost is None else round(float(t[lost] - t[closed_step]), 3),
        "lost_in": None if lost is None else str(trace["phase"][lost]) if "phase" in trace else None,
        "lost_tcp_z_m": None if lost is None else round(float(tcp[lost, 2, 3]), 4),
        "slip_m": round(float(shift[before]), 4),
        "turn_deg": round(float(turn[before]), 1),
        "accel_at_loss_mps2": None if lost is None else round(float(np.max(around, initial=0.0)), 2),
        "peak_accel_mps2": round(float(np.max(holding, initial=0.0)), 2),
    }
