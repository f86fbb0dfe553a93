"""Grasp trials: the ground truth's own grasps executed one at a time from one settled pile.

Where the pick loop's figures mix perception and execution, a trial asks execution alone: does a
grasp the ground truth calls executable hold? Each pile settles as in every experiment (the same
pile seeds); of each object's ground-truth grasps (``tasks.ground_truth``) up to ``per_object``
are drawn with a seeded stream. For each, the pile is put back as it settled
(``env.set_state_dict``), the arm starts with its camera ``start_height_m`` over the grasp,
chooses it as the pick loop does over the pile's true surface (``arm.choose_grasp``: raised to
clear walls and surface) and executes it, while a ``GripTrace`` records the object in the hand.
Each trial's record is written to ``trials.jsonl`` as it happens; a run into the same folder
resumes. ``summarize_trials`` counts the outcomes, and of the grasps that fail, when and how.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from mvp_tasks.datatypes import Grasp, HeightField
from mvp_tasks.experiment.grip_trace import GripTrace, grip_summary
from mvp_tasks.experiment.results import ResultsFile
from mvp_tasks.fates import object_kind

TRIALS_FILE = "trials.jsonl"


def draw_trial_grasps(object_index: np.ndarray, per_object: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of up to ``per_object`` grasps of each object (``object_index`` (M,) of the ground
    truth's grasps), drawn without replacement, object by object in ascending order."""
    object_index = np.asarray(object_index).reshape(-1)
    picked = []
    for obj in np.unique(object_index):
        own = np.flatnonzero(object_index == obj)
        picked.extend(rng.choice(own, size=min(per_object, len(own)), replace=False).tolist())
    return np.asarray(picked, dtype=np.int64)


def true_surface(world, sample_m: float = 0.001) -> HeightField:
    """The height field the hand must clear: the pile's true top surface sampled every ``sample_m``
    and averaged over each of the grid map's cells (as the map averages the points it sees, and
    the labels their 1 mm height map)."""
    spec = world.grasp_map.spec
    k = max(1, int(round(spec.cell_size_m / sample_m)))
    fine = spec.origin_xy[0] + (np.arange(spec.cells * k) + 0.5) * (spec.cell_size_m / k)
    fine_y = spec.origin_xy[1] + (np.arange(spec.cells * k) + 0.5) * (spec.cell_size_m / k)
    gx, gy = np.meshgrid(fine, fine_y, indexing="ij")
    top = world.ground_truth.surface_heights(np.c_[gx.ravel(), gy.ravel()]).reshape(spec.cells * k, -1)
    heights = top.reshape(spec.cells, k, spec.cells, k).mean(axis=(1, 3))
    return world.arm.height_field(heights, spec)


def run_trial(world, settings, truth, index: int, state: dict, surface: HeightField, start_height_m: float
              ) -> dict:
    """Put the pile back to ``state``, execute ground-truth grasp ``index`` of ``truth``; its record."""
    env, arm = world.env.unwrapped, world.arm
    env.set_state_dict(state)
    arm.sync_to_state()
    obj = int(truth.object_index[index])
    surface_point = truth.surface_point_m[index]
    grasp = Grasp(surface_point, float(truth.angle_rad[index]), float(truth.width_m[index]), 1.0)
    arm.move_to_start(camera_xyz=[surface_point[0], surface_point[1], start_height_m])
    choice = arm.choose_grasp([grasp], surface, settings.grasp_depth_m, settings.min_grip_depth_m)
    before = env.object_poses()[obj, :3].astype(np.float64)
    trace = GripTrace(env, arm, obj)
    arm.on_step = trace
    try:
        outcome = arm.execute(choice)
    finally:
        arm.on_step = None
    arrays = trace.arrays()
    closed = int(np.searchsorted(arrays["t_s"], outcome.sim_time_s - 1e-9))
    at_close = arrays["obj"][min(closed, len(arrays["obj"]) - 1), :3, 3] if len(arrays["obj"]) else before
    name = env.object_name(obj)
    return {
        "object": name, "kind": object_kind(name), "material": env.object_models[obj].material,
        "mass_kg": round(float(env.objects[obj]._bodies[0].mass), 4), "object_xyz": np.round(before, 5).tolist(),
        "grasp": {"surface_xyz": np.round(surface_point, 4).tolist(), "angle_rad": round(grasp.angle_rad, 4),
                  "width_m": round(grasp.width_m, 4), "fingertip_z_m": round(float(truth.fingertip_z_m[index]), 4)},
        "executable": bool(choice.executable), "opening_m": round(float(choice.opening_m), 4),
        "raised_m": round(float(outcome.depth_raised_m), 4),
        "reason": str(outcome.reason), "success": bool(outcome.success), "phase": outcome.phase,
        "detail": outcome.detail,
        "held": None if outcome.object_index is None else env.object_name(outcome.object_index),
        "closed_opening_m": None if not np.isfinite(outcome.opening_m) else round(float(outcome.opening_m), 4),
        "pushed_before_close_m": round(float(np.linalg.norm(at_close[:2] - before[:2])), 4),
        **grip_summary(arrays, closed),
    }


def run_trials(world, settings, piles, per_object: int, seed: int, start_height_m: float, out: Path,
               progress=None) -> list[dict]:
    """Every trial of ``piles`` into ``out/trials.jsonl`` (resuming what is there); all records."""
    env = world.env.unwrapped
    with ResultsFile(Path(out) / TRIALS_FILE) as sink:
        done = {(r["pile"], r["trial"]) for r in sink.records}
        for pile in piles:
            pile_seed = settings.pile_seed(pile)
            world.env.reset(seed=pile_seed)
            world.arm.reseed(pile_seed)
            truth = world.ground_truth.grasps()
            picks = draw_trial_grasps(truth.object_index, per_object, np.random.default_rng([seed, pile_seed]))
            if all((pile, k) in done for k in range(len(picks))):
                continue
            state, surface = env.get_state_dict(), true_surface(world)
            for k, index in enumerate(picks):
                if (pile, k) in done:
                    continue
                record = {"pile": int(pile), "pile_seed": int(pile_seed), "trial": k,
                          **run_trial(world, settings, truth, int(index), state, surface, start_height_m)}
                sink.append(record)
                if progress is not None:
                    progress(record)
        return sink.records


def summarize_trials(records: list[dict]) -> dict:
    """Outcome counts overall, for the executable grasps, per kind; and of the failures where
    the object was held, in which motion it was lost, how far it had slipped and turned."""
    executable = [r for r in records if r["executable"]]
    lost = [r for r in records if r["held"] is not None and not r["success"]]
    kinds = sorted({r["kind"] for r in records})
    return {
        "trials": len(records),
        "success": sum(r["success"] for r in records),
        "reasons": dict(Counter(r["reason"] for r in records)),
        "executable": len(executable),
        "executable_success": sum(r["success"] for r in executable),
        "executable_reasons": dict(Counter(r["reason"] for r in executable)),
        "per_kind": {k: [sum(r["success"] for r in records if r["kind"] == k),
                         sum(r["kind"] == k for r in records)] for k in kinds},
        "lost_in": dict(Counter(str(r["lost_in"]) for r in lost)),
        "lost_slip_m_median": _median([r["slip_m"] for r in lost]),
        "lost_turn_deg_median": _median([r["turn_deg"] for r in lost]),
        "held_turn_deg_median": _median([r["turn_deg"] for r in records if r["success"]]),
        "missed_pushed_m_median": _median([r["pushed_before_close_m"] for r in records if r["reason"] == "missed"]),
    }


def _median(values) -> float | None:
    values = [v for v in values if v is not None]
    return round(float(np.median(values)), 4) if values else None
