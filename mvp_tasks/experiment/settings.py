"""The ``experiment`` config group: which piles, when a pile ends, and how grasps are chosen."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from itertools import chain, takewhile
from typing import TYPE_CHECKING

import numpy as np

from mvp_tasks.validation import (
    check_bool,
    check_choice,
    check_in_range,
    check_int,
    check_optional_int,
)

#: What the pick loop does when no grasp is left (``experiment.recovery``): nothing beyond the
#: paper's protocol, or a push (``arm.push_planning``).
RECOVERIES = ("none", "push")

if TYPE_CHECKING:
    from mvp_tasks.datatypes import Grasp, HeightField
    from mvp_tasks.interfaces import GraspMap


@dataclass
class ExperimentSettings:
    """The ``experiment`` config group. It runs piles ``pile_start`` ... ``pile_start + piles - 1``
    (a shard of a longer run: pile seeds depend on ``seed`` and the pile's index only, so shards
    of one row run anywhere and merge in ``scripts/report.py``). ``max_attempts`` None means
    2 x the pile's objects;
    ``grasp_depth_m``: the fingertip centre (TCP) goes this far below the surface the map
    observed at the grasp (the arm still stops on contact and above the floor);
    ``grasp_candidates``: how many of the map's best cells are checked, best first, for one the
    hand can execute (its fingers and body clear the walls and the observed surface while the
    fingertips still reach ``min_grip_depth_m`` below the grasp's surface, or as low as the floor
    lets them); 1 executes the map's best grasp as it is. ``min_candidate_quality``: the cells
    checked after the best one must reach this quality (0, the default: every pickable cell; 0.2
    is GG-CNN's own peak threshold): the search for an executable grasp stops where the
    detector no longer calls a cell a grasp. ``skip_bare_cells``: no cell whose observed surface
    is the bin's floor or a wall's top (within 5 mm) is checked, the best one included: nothing
    lies there to grasp. ``attempt_unexecutable`` (the paper's
    protocol): when none of them is executable, the best one is executed all the same (raised to
    clear the walls, its descent stops on contact and the gripper closes there), and a reach whose
    map has no cell to pick counts as a failed attempt (``NO_GRASP``); false: either ends the pile
    (``NO_GRASP``, not an attempt). ``judge_grasps``: compare every executed grasp with the ground-truth grasps of the
    settled pile (``grasp_valid`` in the record; about 1 s per attempt). ``align_wrist``: while
    reaching, the camera turns about the vertical at 1 rad/s per radian of the fingers' yaw error
    to the map's best grasp (the authors' code), so the hand arrives aligned with it.
    ``recovery="push"`` (beyond the paper): when the chosen grasp is not executable, or the last
    ``push_after_failures`` attempts failed within ``push_failure_radius_m`` of it, the arm drags
    the object there ``push_distance_m`` instead (``arm.push_planning``), if the hand clears a
    push; never twice in a row. A push is not an attempt; its time counts toward the next one's.
    ``grasp_missing_depth`` (beyond the paper): when the map has no cell to pick, or none the hand
    can execute, grasp an object the camera cannot see, where its rays mostly came back invalid
    (``mapping.missing_depth``; ``pick_loop.unseen_choice``): in the second case only if the hand
    can execute that grasp.
    """

    piles: int = 1
    pile_start: int = 0
    seed: int = 0
    max_attempts: int | None = None
    max_consecutive_failures: int = 5
    min_quality: float = 0.0
    max_reach_steps: int = 200
    grasp_depth_m: float = 0.01
    grasp_candidates: int = 1000
    min_candidate_quality: float = 0.0
    skip_bare_cells: bool = True
    min_grip_depth_m: float = 0.015
    align_wrist: bool = True
    attempt_unexecutable: bool = True
    judge_grasps: bool = False
    record_video: bool = False
    torch_threads: int = 1
    recovery: str = "none"
    push_distance_m: float = 0.08
    push_after_failures: int = 2
    push_failure_radius_m: float = 0.03
    grasp_missing_depth: bool = False

    def __post_init__(self) -> None:
        for name in ("piles", "pile_start", "seed", "max_consecutive_failures", "max_reach_steps",
                     "grasp_candidates", "torch_threads"):
            check_int(f"experiment.{name}", getattr(self, name), 0 if name in ("pile_start", "seed") else 1)
        check_optional_int("experiment.max_attempts", self.max_attempts, 1)
        check_in_range("experiment.min_quality", self.min_quality, 0.0, 1.0)
        check_in_range("experiment.min_candidate_quality", self.min_candidate_quality, 0.0, 1.0)
        check_in_range("experiment.grasp_depth_m", self.grasp_depth_m, 0.0, 0.1, "m")
        check_in_range("experiment.min_grip_depth_m", self.min_grip_depth_m, 0.0, 0.1, "m")
        for name in ("align_wrist", "skip_bare_cells", "attempt_unexecutable", "judge_grasps", "record_video",
                     "grasp_missing_depth"):
            check_bool(f"experiment.{name}", getattr(self, name))
        check_choice("experiment.recovery", self.recovery, RECOVERIES)
        check_in_range("experiment.push_distance_m", self.push_distance_m, 0.0, 0.2, "m", low_open=True)
        check_int("experiment.push_after_failures", self.push_after_failures, 1)
        check_in_range("experiment.push_failure_radius_m", self.push_failure_radius_m, 0.0, 0.3, "m")

    @property
    def pile_indices(self) -> range:
        """The indices of the piles this run covers."""
        return range(self.pile_start, self.pile_start + self.piles)

    def pile_seed(self, pile: int) -> int:
        """The seed of pile ``pile``: every configuration of a sweep sees the same piles."""
        return int(np.random.SeedSequence([self.seed, pile]).generate_state(1)[0] % (2**31))

    def candidates_of(self, grasp_map: GraspMap, field: HeightField | None = None) -> Iterator[Grasp]:
        """The map's cells the pick loop checks, best first, for one the hand can execute: its
        best cell, then the next ``grasp_candidates - 1`` while their quality reaches
        ``min_candidate_quality``; with ``skip_bare_cells``, of the cells whose surface is not
        ``field``'s floor or wall top (``HeightField.is_bare``)."""
        cells = grasp_map.grasp_candidates(self.grasp_candidates)
        if self.skip_bare_cells and field is not None:
            cells = (g for g in cells if not field.is_bare(g.center_xyz)[0])
        best = next(cells, None)
        if best is None:
            return iter(())
        return chain([best], takewhile(lambda g: g.quality >= self.min_candidate_quality, cells))
