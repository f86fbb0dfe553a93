"""What a pick run records: one :class:`AttemptRecord` per attempt and one pile summary per pile,
with every reason an attempt, a reach or a pile can end for, spelled here once.

``AttemptRecord.to_json`` gives the line ``results.jsonl`` holds; the reports read those lines
back as plain dicts (``record["reason"] == NO_GRASP``), so the file stays readable by anything
that reads JSON.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from mvp_tasks.datatypes import GRASP_REASONS

#: The reason of an attempt that executed nothing: no candidate was left to execute (see
#: ``NotExecuted`` for why). Not an attempt in the success rate (``metrics.summarize``).
NO_GRASP = "no_grasp"
#: The reason of a push made instead of a grasp (``experiment.recovery=push``): not an attempt;
#: its time counts toward the next attempt's (``push_time_s``).
PUSHED = "pushed"
#: Every value ``AttemptRecord.reason`` takes: an executed grasp's outcome, ``NO_GRASP`` or ``PUSHED``.
ATTEMPT_REASONS = (*GRASP_REASONS, NO_GRASP, PUSHED)


def is_grasp_attempt(record: dict) -> bool:
    """Whether a record is an attempt of the success rate: an executed grasp, not ``NO_GRASP`` or ``PUSHED``."""
    return record["reason"] not in (NO_GRASP, PUSHED)


class NotExecuted(StrEnum):
    """Why a ``NO_GRASP`` attempt executed nothing (its ``detail``)."""

    NO_CELL = "no cell the map may pick"
    NOT_EXECUTABLE = "no grasp the hand can execute"
    BELOW_MIN_QUALITY = "no grasp of min_quality"


class ReachEnd(StrEnum):
    """How a reach ended (``AttemptRecord.reach``); a stopped reach records ``"reach_stopped:<why>"``."""

    COMPLETE = "complete"
    TIMEOUT = "reach_timeout"
    STOPPED = "reach_stopped"

    @classmethod
    def stopped(cls, why: str) -> str:
        return f"{cls.STOPPED}:{why}"


class PileEnd(StrEnum):
    """Why a pile ended (the pile summary's ``end``)."""

    BIN_EMPTY = "bin_empty"
    NO_GRASP = NO_GRASP
    CONSECUTIVE_FAILURES = "max_consecutive_failures"
    MAX_ATTEMPTS = "max_attempts"


@dataclass(frozen=True)
class AttemptKey:
    """Which attempt of which pile: ``objects_in_bin`` counted before it started."""

    pile: int
    pile_seed: int
    attempt: int
    objects_in_bin: int


@dataclass(frozen=True)
class Reach:
    """One reach: the views taken, the camera's path (rounded to 0.1 mm) and how it ended."""

    viewpoints: int
    trajectory: list
    end: str


@dataclass(frozen=True)
class Judgement:
    """What the simulator knows of a grasp before it is executed: the object under its centre and,
    when the grasps are judged, whether it matches one of the pile's ground-truth grasps, and if
    not, why (``judge.unmatched_because``)."""

    target_object: str | None
    grasp_valid: bool | None = None
    ground_truth_grasps: int | None = None
    ground_truth_objects: int | None = None
    unmatched_because: str | None = None

    def to_json(self) -> dict:
        out = {"target_object": self.target_object}
        if self.grasp_valid is not None:
            out.update(grasp_valid=self.grasp_valid, ground_truth_grasps=self.ground_truth_grasps,
                       ground_truth_objects=self.ground_truth_objects, unmatched_because=self.unmatched_because)
        return out


@dataclass(frozen=True)
class Execution:
    """How an executed grasp was chosen and how the arm fared: where it came from
    (``ExecutableChoice.source``), the map's observations in its cell, its rank among the
    candidates, whether the hand could execute it, the opening, its distance to the nearest wall,
    the raise, the phase it ended in, what it struck, and what it held."""

    source: str
    grasp_observations: int
    candidate_rank: int
    executable: bool
    opening_m: float
    wall_margin_m: float
    raised_m: float
    phase: str
    struck_link: str | None
    struck_fixture: str | None
    peak_fixture_force_n: float
    held_object: str | None


@dataclass(frozen=True)
class AttemptRecord:
    """One attempt, as ``results.jsonl`` holds it. ``sim_time_s``: from the start of the reach
    until the gripper closed (the paper's time per pick); ``grasp``: the executed grasp's centre,
    angle and width (None when nothing was executed); ``judgement`` and ``execution``: None where
    they do not apply (no ground truth; nothing executed); ``delivered``: the objects the drop bin
    gained during the attempt, and ``escaped``: those that were in a bin before it and are out of
    both after it, with where they are (``fates.Fate``); ``moved``: every object whose fate the
    attempt changed, with its fates before and after (``fates.fate_moves``); ``push``: what a ``PUSHED`` record's
    push did (``arm.push_planning.PushChoice.to_json`` and how it ended), and ``push_time_s``: the
    push (reach, drag and retreat) before this attempt, included in ``sim_time_s``;
    ``wall_time_s`` / ``cpu_time_s``: what the attempt cost this machine, the wall clock and the
    process's CPU time (every thread), outside the records' equality."""

    key: AttemptKey
    reach: Reach
    success: bool
    reason: str
    sim_time_s: float
    transport_time_s: float
    quality: float | None
    entropy: float | None
    grasp: dict | None
    detail: str
    judgement: Judgement | None = None
    execution: Execution | None = None
    delivered: tuple[str, ...] = ()
    escaped: dict[str, str] = field(default_factory=dict)
    moved: dict[str, tuple[str, str]] = field(default_factory=dict)
    push: dict | None = None
    push_time_s: float = 0.0
    wall_time_s: float = field(default=0.0, compare=False)
    cpu_time_s: float = field(default=0.0, compare=False)

    def __post_init__(self) -> None:
        if self.reason not in ATTEMPT_REASONS:
            raise ValueError(f"AttemptRecord.reason must be one of {ATTEMPT_REASONS}, got {self.reason!r}")

    def to_json(self) -> dict:
        """The record as one JSON object, its fields in a fixed, readable order."""
        k, r = self.key, self.reach
        out = {"pile": k.pile, "pile_seed": k.pile_seed, "attempt": k.attempt, "objects_in_bin": k.objects_in_bin,
               "viewpoints": r.viewpoints, "trajectory": r.trajectory, "reach": r.end}
        if self.judgement is not None:
            out.update(self.judgement.to_json())
        out.update(success=bool(self.success), reason=str(self.reason), sim_time_s=self.sim_time_s,
                   transport_time_s=self.transport_time_s, quality=self.quality, entropy=self.entropy,
                   grasp=self.grasp)
        if self.execution is None:
            out["detail"] = self.detail
        else:
            executed = vars(self.execution).copy()
            held = executed.pop("held_object")
            out.update(executed, detail=self.detail, held_object=held)
        if self.push is not None:
            out["push"] = self.push
        if self.push_time_s:
            out["push_time_s"] = self.push_time_s
        out.update(delivered=list(self.delivered), escaped=dict(self.escaped),
                   moved={name: list(fates) for name, fates in self.moved.items()},
                   wall_time_s=self.wall_time_s, cpu_time_s=self.cpu_time_s)
        return out


def grasp_json(center_xyz: np.ndarray, angle_rad: float, width_m: float) -> dict:
    """An executed grasp as the record keeps it (its centre rounded to 0.1 mm)."""
    return {"center_xyz": np.round(center_xyz, 4), "angle_rad": angle_rad, "width_m": width_m}
