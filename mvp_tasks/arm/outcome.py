"""What the arm reports: the result of one reaching step and of one grasp attempt. Pure Python."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Every way a grasp attempt can end (``GraspOutcome.reason``).
GRASP_REASONS = ("success", "dropped", "missed", "collision", "unreachable", "timeout")


@dataclass(frozen=True)
class FollowResult:
    """One 10 Hz step of Cartesian velocity reaching.

    ``followed``: the camera moved as commanded (possibly ``clipped`` to the workspace);
    otherwise the arm held still for the step and ``reason`` says why: ``"joint_limit"``,
    ``"no_convergence"`` (no IK) or ``"velocity_limit"`` (the step needs
    joint speeds over the limits, e.g. near a singularity). ``camera_xyz``: the commanded
    camera position at the end of the step (world, m). Truthy when followed.
    """

    followed: bool
    reason: str
    camera_xyz: np.ndarray
    clipped: bool = False

    def __bool__(self) -> bool:
        return self.followed


@dataclass(frozen=True)
class GraspOutcome:
    """How one ``execute_grasp`` ended; ``success`` is ``reason == "success"``.

    ``sim_time_s``: simulated seconds from the start of the reach (``move_to_start``) until
    the gripper had closed, or until the attempt was abandoned (the paper's time per pick);
    ``transport_time_s``: simulated seconds after that (lift, transport, release, or the
    retreat after a failure), reported separately as the paper did.
    ``object_index``: the object held after closing (index into ``env.objects``), if any;
    ``opening_m``: the finger opening once closed, ``finger_angle_rad`` the measured
    direction of the finger axis about world z just before closing ([0, pi), to compare
    with the grasp's ``angle_rad``); ``peak_fixture_force_n``: the largest
    contact force between the robot and the bins or the ground during the attempt;
    ``depth_raised_m``: how far the grasp was raised to keep the fingertips off the floor
    (``min_tcp_height_m``) and the hand above the bin walls;
    ``detail``: a few words on a failure; ``phase``: where the attempt ended ("plan",
    "pregrasp", "descent", "close", "lift", "transport", "release"); for a collision
    ``struck_link`` and ``struck_fixture`` name the robot link and the fixture (bin wall or
    floor, ground) that met over ``collision_force_n``.
    """

    reason: str
    sim_time_s: float
    transport_time_s: float = 0.0
    object_index: int | None = None
    opening_m: float = float("nan")
    finger_angle_rad: float = float("nan")
    peak_fixture_force_n: float = 0.0
    depth_raised_m: float = 0.0
    detail: str = ""
    phase: str = ""
    struck_link: str = ""
    struck_fixture: str = ""
    success: bool = field(init=False)

    def __post_init__(self) -> None:
        if self.reason not in GRASP_REASONS:
            raise ValueError(f"GraspOutcome.reason must be one of {GRASP_REASONS}, got {self.reason!r}")
        object.__setattr__(self, "success", self.reason == "success")
