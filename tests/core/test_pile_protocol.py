"""When a pile ends, on a pick loop driven through its protocols alone (no simulator)."""

from __future__ import annotations

import numpy as np
import pytest

from mvp_tasks.datatypes import (
    ExecutableChoice,
    ExecutionRule,
    GraspOutcome,
    GridSpec,
    HeightField,
    PushChoice,
    PushOutcome,
    YawOption,
)
from mvp_tasks.experiment.pick_loop import UNSEEN_PREGRASP_Z_M, PickWorld, run_pile
from mvp_tasks.experiment.records import NO_GRASP, PUSHED, PileEnd
from mvp_tasks.experiment.settings import ExperimentSettings
from mvp_tasks.interfaces import Grasp
from mvp_tasks.mapping.missing_depth import MissingDepthMap


class Env:
    def reset(self, seed=None):
        pass


class Bins:
    """A pile of ``objects``, each with its fate; each success delivers the first one in the bin."""

    BIN_INNER_M = 0.30

    def __init__(self, objects: int):
        self.object_count = objects
        self.fates = {f"object_{i}": "in_bin" for i in range(objects)}

    def object_name(self, index: int) -> str:
        return f"object_{index}"

    def count_objects_in_bin(self) -> int:
        return sum(f == "in_bin" for f in self.fates.values())

    def count_objects_in_drop_bin(self) -> int:
        return sum(f == "delivered" for f in self.fates.values())

    def object_fates(self) -> dict[str, str]:
        return dict(self.fates)

    def object_poses(self) -> np.ndarray:
        return np.zeros((self.object_count, 7))

    def object_materials(self) -> dict[str, str]:
        return dict.fromkeys(self.fates, "matte") | {"object_0": "black"}

    def object_lies(self) -> dict[str, str]:
        return {n: "wall" for n, f in self.fates.items() if f == "in_bin"}

    def move(self, fate: str, count: int = 1) -> None:
        for name in [n for n, f in self.fates.items() if f == "in_bin"][:count]:
            self.fates[name] = fate


class Arm:
    """Reaches nowhere; its choices are ``executable`` or not (with ``has_cell``, one of its own,
    as the fake map gives no candidates; else the first it is given, ``unseen_executable`` or
    not, by default as ``executable``), and every grasp succeeds while
    ``successes`` last (an unexecutable one never does). It keeps what it chose over which field."""

    speed_mps, control_period_s, camera_xyz, sim_time_s = 0.1, 0.1, np.array([0.0, 0.0, 0.5]), 1.0

    def __init__(self, bins: Bins, executable: bool, has_cell: bool = True, successes: int = 0,
                 side_effect: tuple[str, int] | None = None, pushable: bool = True,
                 unseen_executable: bool | None = None):
        self.bins, self.executable, self.has_cell, self.successes = bins, executable, has_cell, successes
        self.executed, self.side_effect = 0, side_effect  # the first grasp also moves (fate, count) objects
        self.pushable, self.pushes = pushable, 0  # a push, when asked for, is possible; how many were made
        self.chosen, self.fields = [], []
        self.unseen_executable = executable if unseen_executable is None else unseen_executable

    def reseed(self, seed): pass
    def move_to_start(self): pass
    def yaw_rate_toward(self, angle_rad): return 0.0
    def height_field(self, heights_m=None, grid=None): return HeightField(0.15, 0.1, heights_m=heights_m, grid=grid)

    def execution_rule(self, grasp_depth_m, min_grip_depth_m): return ExecutionRule(grasp_depth_m, min_grip_depth_m)

    def choose_grasp(self, candidates, field, grasp_depth_m, min_grip_depth_m):
        candidates = list(candidates)
        self.fields.append(field)
        if not candidates and not self.has_cell:
            return None
        grasp = candidates[0] if candidates else Grasp(np.array([0.0, 0.0, 0.02]), 0.0, 0.03, quality=0.8)
        executable = self.unseen_executable if candidates else self.executable  # the map gives the fake none
        return ExecutableChoice(grasp, 0, grasp.center_xyz, 0.03, (YawOption(0.0, 0.0),), executable)

    def execute(self, choice):
        self.executed += 1
        self.chosen.append(choice)
        if self.side_effect is not None and self.executed == 1:
            self.bins.move(*self.side_effect)
        if choice.executable and self.successes > 0:
            self.successes -= 1
            self.bins.move("delivered")
            return GraspOutcome("success", 2.0, object_index=0)
        return GraspOutcome("missed", 2.0)


    def choose_push(self, field, xy, distance_m):
        if not self.pushable:
            return None
        return PushChoice(np.asarray(xy), np.array([1.0, 0.0]), distance_m, 0.03, np.pi / 2, "open")

    def push(self, choice):
        self.pushes += 1
        return PushOutcome("done", 1.5, 0.5, touched=True)


class Map:
    spec, edge_cells = GridSpec(), 1

    def reset(self, keep_failures=True): pass
    def add_failure(self, xy): pass
    def grasp_candidates(self, limit): return iter(())
    def best_grasp(self): return None
    def mean_height(self): return np.full(self.spec.shape, np.nan)
    @property
    def observation_count(self): return np.zeros(self.spec.shape)


class Policy:
    viewpoints = 1

    def reset(self, start_xyz): pass
    def wants_observation(self, camera_xyz): return False
    def command(self, grasp_map, camera_xyz): return None


class SeenMap(Map):
    """A map with no cell to pick over an observed 3 cm object at (0.05, 0.05)."""

    def mean_height(self):
        heights = np.full(self.spec.shape, 0.0)
        i, j = self.spec.cell_of(np.array([0.05, 0.05]))
        heights[i - 2:i + 3, j - 2:j + 3] = 0.03
        return heights


class SeenThrough(MissingDepthMap):
    """Half the rays over each of ``discs`` ((x, y, radius) metres) come back invalid in every reach."""

    def __init__(self, *discs):
        self.discs = discs
        super().__init__(Map.spec)

    def reset(self):
        super().reset()
        g = np.arange(-0.17, 0.17, 0.001) + 0.0005
        xy = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
        inside = np.zeros(len(xy), bool)
        for x, y, r in self.discs:
            inside |= np.linalg.norm(xy - [x, y], axis=1) <= r
        self.add_view(xy, inside & (np.arange(len(xy)) % 2 == 0))


def _pile(arm_kwargs: dict, objects: int = 3, grasp_map=None, missing_depth=None, **settings):
    bins = Bins(objects)
    arm = Arm(bins, **arm_kwargs)
    world = PickWorld(env=Env(), bins=bins, camera=None, arm=arm, predictor=None,
                      grasp_map=Map() if grasp_map is None else grasp_map, policy=Policy(),
                      missing_depth=missing_depth)
    records = []

    def add(record):
        records.append(record)
        return True

    return run_pile(world, ExperimentSettings(**settings), 0, add), records, arm


def test_the_last_object_nothing_can_execute_still_gets_attempts_until_the_failure_limit():
    summary, records, arm = _pile({"executable": False})
    assert summary["end"] == PileEnd.CONSECUTIVE_FAILURES and summary["attempts"] == 5
    assert arm.executed == 5 and all(r["reason"] == "missed" and r["executable"] is False for r in records)


def test_the_early_end_stops_at_the_first_unexecutable_choice():
    summary, records, arm = _pile({"executable": False}, attempt_unexecutable=False)
    assert summary["end"] == PileEnd.NO_GRASP and summary["attempts"] == 1 and arm.executed == 0
    assert records[0]["reason"] == NO_GRASP and records[0]["detail"] == "no grasp the hand can execute"


def test_a_map_with_no_cell_counts_as_a_failure_under_the_papers_protocol():
    summary, records, arm = _pile({"executable": True, "has_cell": False})
    assert summary["end"] == PileEnd.CONSECUTIVE_FAILURES and len(records) == 5 and arm.executed == 0
    assert {r["detail"] for r in records} == {"no cell the map may pick"}


@pytest.mark.parametrize(("objects", "successes", "end", "attempts"), [
    (3, 3, PileEnd.BIN_EMPTY, 3), (5, 2, PileEnd.CONSECUTIVE_FAILURES, 7), (3, 2, PileEnd.MAX_ATTEMPTS, 6)])
def test_a_pile_runs_until_the_bin_is_empty_or_the_failures_end_it(objects, successes, end, attempts):
    summary, records, _ = _pile({"executable": True, "successes": successes}, objects)
    assert summary["end"] == end and summary["attempts"] == attempts  # at most 2 x objects attempts
    assert summary["picked"] == successes and summary["objects_left"] == objects - successes


def test_max_attempts_caps_a_pile():
    summary, _, _ = _pile({"executable": False}, max_attempts=3)
    assert summary["end"] == PileEnd.MAX_ATTEMPTS and summary["attempts"] == 3


def test_every_object_is_accounted_for_and_each_attempt_says_what_it_moved():
    summary, records, _ = _pile({"executable": True, "successes": 2, "side_effect": ("floor", 1)}, objects=4)
    assert records[0]["delivered"] == ["object_1"] and records[0]["escaped"] == {"object_0": "floor"}
    assert records[1]["delivered"] == ["object_2"] and records[1]["escaped"] == {}
    counts = summary["fate_counts"]
    assert sum(counts.values()) == summary["objects"] == 4
    assert counts["delivered"] == 2 == summary["picked"] and counts["floor"] == 1 and counts["in_bin"] == 1
    assert summary["fates"]["object_0"] == "floor" and summary["materials"]["object_0"] == "black"
    assert summary["left"] == {"object_3": {"kind": "object", "lies": "wall", "covered": False}}  # no ground truth


def test_an_attempt_that_delivers_two_objects_says_so():
    _, records, _ = _pile({"executable": True, "successes": 1, "side_effect": ("delivered", 1)}, objects=3)
    assert records[0]["success"] and records[0]["delivered"] == ["object_0", "object_1"]


def test_a_push_replaces_an_unexecutable_grasp_once_and_its_time_joins_the_next_attempt():
    summary, records, arm = _pile({"executable": False}, recovery="push")
    reasons = [r["reason"] for r in records]
    assert reasons == [PUSHED, "missed"] * 5  # never two pushes in a row; a push is not a failure
    assert summary["end"] == PileEnd.CONSECUTIVE_FAILURES and summary["attempts"] == 5 and summary["pushes"] == 5
    assert arm.pushes == 5 and arm.executed == 5
    push = records[0]
    assert push["push"]["status"] == "done" and push["push"]["why"] == "open" and push["push"]["time_s"] == 2.0
    assert push["sim_time_s"] == 2.0 and "executable" not in push
    assert records[1]["push_time_s"] == 2.0 and records[1]["sim_time_s"] == 4.0  # 2 s of grasp + the push


def test_without_a_push_the_hand_clears_the_protocol_goes_on_as_the_papers():
    summary, records, arm = _pile({"executable": False, "pushable": False}, recovery="push")
    assert [r["reason"] for r in records] == ["missed"] * 5 and arm.pushes == 0 and summary["pushes"] == 0


def test_an_executable_grasp_is_pushed_after_failing_twice_in_the_same_place():
    summary, records, arm = _pile({"executable": True}, recovery="push", push_after_failures=2)
    assert [r["reason"] for r in records][:5] == ["missed", "missed", PUSHED, "missed", "missed"]
    assert summary["attempts"] == 5 and arm.executed == 5


def test_with_no_cell_to_pick_the_highest_object_seen_is_pushed():
    summary, records, arm = _pile({"executable": True, "has_cell": False}, grasp_map=SeenMap(), recovery="push")
    assert [r["reason"] for r in records] == [PUSHED, NO_GRASP] * 5 and arm.pushes == 5
    assert np.abs(np.asarray(records[0]["push"]["start_xy"]) - 0.05).max() <= 0.0125  # on the object
    assert records[0]["grasp"] is None and records[0]["quality"] is None
    _, records, arm = _pile({"executable": True, "has_cell": False}, recovery="push")  # nothing seen
    assert [r["reason"] for r in records] == [NO_GRASP] * 5 and arm.pushes == 0


def test_with_no_cell_to_pick_an_object_the_camera_cannot_see_is_grasped_from_above():
    unseen = SeenThrough((-0.05, 0.04, 0.03))
    summary, records, arm = _pile({"executable": True, "has_cell": False, "successes": 1}, objects=1,
                                  missing_depth=unseen, grasp_missing_depth=True)
    assert summary["end"] == PileEnd.BIN_EMPTY and [r["reason"] for r in records] == ["success"]
    assert records[0]["source"] == "missing_depth" and records[0]["delivered"] == ["object_0"]
    (choice,) = arm.chosen
    assert np.abs(choice.grasp.center_xyz[:2] - [-0.05, 0.04]).max() <= 0.0025
    assert choice.grasp.width_m == pytest.approx(0.06, abs=0.005) and choice.pregrasp_z_m == UNSEEN_PREGRASP_Z_M
    assert choice.grasp.center_xyz[2] == pytest.approx(0.012 + 0.01)  # the fingertips as low as the rule lets them
    _, records, arm = _pile({"executable": True, "has_cell": False}, objects=1, missing_depth=SeenThrough())
    assert [r["reason"] for r in records] == [NO_GRASP] * 2 and arm.executed == 0  # nothing lost: nothing there


def test_the_other_unseen_objects_count_as_tall_and_one_the_hand_cannot_grasp_is_pushed_from_above():
    unseen = SeenThrough((-0.05, 0.04, 0.03), (0.06, -0.05, 0.025))
    _, records, arm = _pile({"executable": False, "has_cell": False}, objects=1, missing_depth=unseen,
                            grasp_missing_depth=True, recovery="push")
    assert records[0]["reason"] == PUSHED and records[0]["push"]["pregrasp_z_m"] == UNSEEN_PREGRASP_Z_M
    assert np.abs(np.asarray(records[0]["push"]["start_xy"]) - [-0.05, 0.04]).max() <= 0.0025  # the widest
    assert records[1]["reason"] == "missed" and records[1]["source"] == "missing_depth"
    first, second = arm.fields[1:3]  # after the map's: one per blob, the widest's, then the other's
    spec = Map.spec
    assert first.heights_m[tuple(spec.cell_of(np.array([0.06, -0.05])))] == UNSEEN_PREGRASP_Z_M
    assert not first.heights_m[tuple(spec.cell_of(np.array([-0.05, 0.04])))] > 0
    assert second.heights_m[tuple(spec.cell_of(np.array([-0.05, 0.04])))] == UNSEEN_PREGRASP_Z_M


def test_an_unseen_object_the_hand_can_grasp_goes_before_a_seen_one_it_cannot():
    unseen = SeenThrough((-0.05, 0.04, 0.03))
    _, records, arm = _pile({"executable": False, "unseen_executable": True, "successes": 1}, objects=2,
                            missing_depth=unseen)
    assert records[0]["reason"] == "success" and records[0]["source"] == "missing_depth"
    _, records, arm = _pile({"executable": False, "unseen_executable": False}, objects=2, missing_depth=unseen)
    assert records[0]["source"] == "map"  # neither executable: the map's, tried anyway under the protocol
    _, records, arm = _pile({"executable": True, "unseen_executable": True}, objects=2, missing_depth=unseen)
    assert {r["source"] for r in records} == {"map"}  # the map's executable grasp first
