"""What a pile leaves in the pick bin, and why: each object's kind, how it lies (``fates.Lie``)
and whether the last reach's map held a candidate over it that the hand could execute."""

from __future__ import annotations

import numpy as np

from mvp_tasks.experiment.settings import ExperimentSettings
from mvp_tasks.fates import object_kind


def covered_objects(world, settings: ExperimentSettings, objects: set[int]) -> set[int]:
    """Of ``objects`` (indices into the pile), those under a candidate of the grasp map (as the last
    reach left it, the objects as they lie now) that the hand can execute: the same clearance
    check as the attempt's choice (``PickingArm.choose_grasp``), one candidate at a time."""
    truth, grasp_map, arm = world.ground_truth, world.grasp_map, world.arm
    field = arm.height_field(grasp_map.mean_height(), grasp_map.spec)
    candidates = list(settings.candidates_of(grasp_map, field))
    if truth is None or not candidates or not objects:
        return set()
    owners = truth.objects_under(np.array([g.center_xyz[:2] for g in candidates]))
    covered: set[int] = set()
    for grasp, owner in zip(candidates, owners):
        if owner in objects and owner not in covered:
            choice = arm.choose_grasp([grasp], field, settings.grasp_depth_m, settings.min_grip_depth_m)
            if choice is not None and choice.executable:
                covered.add(owner)
    return covered


def left_in_bin(world, settings: ExperimentSettings) -> dict[str, dict]:
    """Each object left in the pick bin, by name: its ``kind``, how it ``lies`` and whether an
    executable candidate ``covered`` it."""
    bins = world.bins
    lies = bins.object_lies()
    index = {bins.object_name(i): i for i in range(bins.object_count)}
    covered = covered_objects(world, settings, {index[name] for name in lies})
    return {name: {"kind": object_kind(name), "lies": lie, "covered": index[name] in covered}
            for name, lie in lies.items()}
