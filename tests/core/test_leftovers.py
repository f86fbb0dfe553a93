"""What a pile leaves: which objects left in the bin an executable candidate covered."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from mvp_tasks.datatypes import ExecutableChoice, GridSpec, HeightField, YawOption
from mvp_tasks.experiment.leftovers import covered_objects, left_in_bin
from mvp_tasks.experiment.settings import ExperimentSettings
from mvp_tasks.interfaces import Grasp


def _grasp(x: float) -> Grasp:
    return Grasp(np.array([x, 0.0, 0.02]), 0.0, 0.03, quality=0.5)


class Truth:
    """Object k lies under x in [k/10, k/10 + 0.1); the floor at x < 0."""

    def objects_under(self, xy):
        return [None if x < 0 else int(x * 10) for x, _ in xy]


class Arm:
    """Executes a candidate when its x is an even number of centimetres."""

    def __init__(self):
        self.checked = []

    def height_field(self, heights_m=None, grid=None):
        return HeightField(0.15, 0.1, heights_m=heights_m, grid=grid)

    def choose_grasp(self, candidates, field, grasp_depth_m, min_grip_depth_m):
        (grasp,) = candidates
        self.checked.append(round(float(grasp.center_xyz[0]), 2))
        executable = round(grasp.center_xyz[0] * 100) % 2 == 0
        return ExecutableChoice(grasp, 0, grasp.center_xyz, 0.03, (YawOption(0.0, 0.0),), executable)


class Map:
    spec = GridSpec()

    def __init__(self, xs):
        self.xs = xs

    def grasp_candidates(self, limit):
        return iter([_grasp(x) for x in self.xs][:limit])

    def mean_height(self):
        return np.full(self.spec.shape, np.nan)


#: The hand-made candidates run past the 30 cm bin's walls (x up to 0.34): none is a bare cell here.
EVERY_CELL = ExperimentSettings(skip_bare_cells=False)


def _world(xs, lies=None):
    bins = SimpleNamespace(object_count=4, object_name=lambda i: f"obj{i:02d}_household_box_00{i}",
                           object_lies=lambda: lies or {})
    return SimpleNamespace(ground_truth=Truth(), grasp_map=Map(xs), arm=Arm(), bins=bins)


def test_an_object_is_covered_by_an_executable_candidate_over_it_checked_once():
    world = _world([0.11, 0.12, 0.13, 0.21, -0.05, 0.31, 0.34])
    assert covered_objects(world, EVERY_CELL, {1, 2, 3}) == {1, 3}
    # object 1: 0.11 is not executable, 0.12 is, 0.13 is then skipped; 2 never is; 3: 0.34 after 0.31
    assert world.arm.checked == [0.11, 0.12, 0.21, 0.31, 0.34]


def test_left_in_bin_names_kind_lie_and_cover():
    world = _world([0.12, 0.21], lies={"obj01_household_box_001": "wall", "obj02_household_box_002": "corner"})
    assert left_in_bin(world, EVERY_CELL) == {
        "obj01_household_box_001": {"kind": "box", "lies": "wall", "covered": True},
        "obj02_household_box_002": {"kind": "box", "lies": "corner", "covered": False}}
