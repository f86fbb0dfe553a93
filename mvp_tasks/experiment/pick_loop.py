"""The pick loop (Morrison et al. 2019, Sec. V): reach while observing, choose, execute, repeat.

An attempt is three steps:

1. **reach**: reset the grid map (the failure map persists), move to the jittered start at
   z_max, then at 10 Hz read a wrist frame, predict, add it to the map, ask the policy, and
   follow its velocity at 0.1 m/s until the policy stops;
2. **choose**: of the map's ranked grasps, the first the hand can execute (``arm.clearance``:
   it clears the walls and the observed surface), or why there is none;
3. **execute**: the arm executes that choice as it is; a failed grasp goes into the failure map.
   With ``recovery="push"`` (beyond the paper), a choice the hand cannot execute, or one where
   the last attempts failed, is pushed free instead (``arm.push_planning``), and so is the
   highest object seen when the map has no cell to pick, when the hand clears a push: a record
   of its own (``PUSHED``), its time added to the next attempt's. With ``grasp_missing_depth``
   (beyond the paper), where the camera's depth kept coming back invalid (``mapping.missing_depth``)
   an object it cannot see is grasped blind, when the map has no cell to pick or none the hand
   can execute.

A pile ends when the bin is empty, after ``max_attempts`` attempts or
``max_consecutive_failures`` failures in a row (the paper: until the bin is empty); without
``attempt_unexecutable``, also when nothing is left that the hand can execute (``NO_GRASP``,
this project's early end). Each attempt records the objects it delivered and those it knocked out
of both bins, each pile where every object ended (``fates``) and how the ones left lie
(``leftovers``). Every attempt is written as it happens; a run into a folder that holds results
resumes it (``results.ResumableRun``).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from pathlib import Path

import gymnasium as gym
import numpy as np

from mvp_tasks.arm.push_planning import highest_top
from mvp_tasks.datatypes import ExecutableChoice, Grasp, GraspOutcome, HeightField, PushChoice
from mvp_tasks.experiment.judge import unmatched_because, wall_margin_m
from mvp_tasks.experiment.leftovers import left_in_bin
from mvp_tasks.experiment.observation import floor_rays, to_world
from mvp_tasks.experiment.records import (
    NO_GRASP,
    PUSHED,
    AttemptKey,
    AttemptRecord,
    Execution,
    Judgement,
    NotExecuted,
    PileEnd,
    Reach,
    ReachEnd,
    grasp_json,
    is_grasp_attempt,
)
from mvp_tasks.experiment.results import ResumableRun
from mvp_tasks.experiment.settings import ExperimentSettings
from mvp_tasks.fates import fate_changes, fate_counts, fate_moves
from mvp_tasks.interfaces import (
    GraspMap,
    GraspPredictor,
    PickBins,
    PickingArm,
    ViewpointPolicy,
    WristCamera,
)
from mvp_tasks.mapping.missing_depth import MissingDepthMap
from mvp_tasks.tasks.ground_truth import SceneGroundTruth

__all__ = ["ExperimentSettings", "PickWorld", "run_attempt", "run_experiment", "run_pile"]

log = logging.getLogger(__name__)

#: A blob of missing depth is grasped across its narrowest extent, or else turned by this much at a time.
UNSEEN_TURN_DEG = 30.0
#: ... from a pre-grasp this high over the floor, above the tallest object the world holds (its height is unknown).
UNSEEN_PREGRASP_Z_M = 0.12


@dataclass
class PickWorld:
    """Everything one attempt touches: the env (reset per pile), what the loop asks of its bins and
    its wrist camera (both ``env.unwrapped`` in simulation), the four plugins and the
    simulator's ground truth (the object under each grasp, and the judge's grasps); with
    ``experiment.grasp_missing_depth``, the map of where the depth came back invalid."""

    env: gym.Env
    bins: PickBins
    camera: WristCamera
    arm: PickingArm
    predictor: GraspPredictor
    grasp_map: GraspMap
    policy: ViewpointPolicy
    ground_truth: SceneGroundTruth | None = None
    missing_depth: MissingDepthMap | None = None


def reach(world: PickWorld, settings: ExperimentSettings, video=None) -> Reach:
    """Step 1: from the start, observe and follow the policy until it stops (or the arm cannot follow)."""
    arm, grasp_map, policy = world.arm, world.grasp_map, world.policy
    grasp_map.reset()
    if world.missing_depth is not None:
        world.missing_depth.reset()
    arm.move_to_start()
    policy.reset(arm.camera_xyz)
    trajectory = []
    for _ in range(settings.max_reach_steps):
        camera_xyz = arm.camera_xyz
        trajectory.append(np.round(camera_xyz, 4))
        if policy.wants_observation(camera_xyz):
            observe(world, video)
        velocity = policy.command(grasp_map, camera_xyz)
        if velocity is None:
            return Reach(int(policy.viewpoints), trajectory, ReachEnd.COMPLETE)
        best = grasp_map.best_grasp() if settings.align_wrist else None
        yaw_rate = 0.0 if best is None else arm.yaw_rate_toward(best.angle_rad)
        followed = arm.follow(np.asarray(velocity) * arm.speed_mps, yaw_rate, arm.control_period_s)
        if not followed:  # IK or joint limits: grasp from where it stopped
            log.info("reach stopped at %s: %s", np.round(arm.camera_xyz, 3), followed.reason)
            return Reach(int(policy.viewpoints), trajectory, ReachEnd.stopped(followed.reason))
    return Reach(int(policy.viewpoints), trajectory, ReachEnd.TIMEOUT)


def observe(world: PickWorld, video=None) -> None:
    """One view: read a wrist frame, predict grasps on it and add them to the grasp map."""
    frame = world.camera.read_wrist_frame()
    maps = world.predictor.predict(frame.depth_m, frame.K)
    obs = to_world(frame, maps)
    world.grasp_map.add_observation(obs.points_xyz, obs.quality, obs.angle_rad, obs.width_m)
    if world.missing_depth is not None:
        world.missing_depth.add_view(*floor_rays(frame, maps))
    if video is not None:
        video.add(world.env, frame)


def choose(world: PickWorld, settings: ExperimentSettings, field: HeightField
           ) -> tuple[ExecutableChoice | None, NotExecuted | None]:
    """Step 2: the choice to execute over ``field`` (the map's observed surface), or (the best
    choice or None, why nothing is executed). With a map of missing depth, a grasp of an object
    the camera cannot see (:func:`unseen_choice`) replaces no choice, and replaces one the hand
    cannot execute when the hand can execute it."""
    choice = world.arm.choose_grasp(settings.candidates_of(world.grasp_map, field), field,
                                    settings.grasp_depth_m, settings.min_grip_depth_m)
    if choice is None or not choice.executable:  # an object the camera cannot see, if it does better
        unseen = unseen_choice(world, settings, field)
        choice = unseen if unseen is not None and (choice is None or unseen.executable) else choice
    if choice is None:
        return None, NotExecuted.NO_CELL
    if not choice.executable and not settings.attempt_unexecutable:
        return choice, NotExecuted.NOT_EXECUTABLE
    if choice.grasp.quality < settings.min_quality:
        return choice, NotExecuted.BELOW_MIN_QUALITY
    return choice, None


def unseen_choice(world: PickWorld, settings: ExperimentSettings, field: HeightField) -> ExecutableChoice | None:
    """The grasp of an object the camera cannot see (``mapping.missing_depth``; None without a
    blob of missing depth): of the blobs, the widest first, the first grasp the hand can execute
    over ``field`` and the other blobs (as tall as ``UNSEEN_PREGRASP_Z_M``), else the widest's
    first, flagged not executable. A blob's grasps lie at its centre, across its narrowest extent
    and then at every ``UNSEEN_TURN_DEG`` from it, as wide as the blob is there; their
    surface is put where the fingertips go as low as the floor lets them (the object's height is
    unknown: the descent, from ``UNSEEN_PREGRASP_Z_M``, stops where the fingers touch it)."""
    if world.missing_depth is None:
        return None
    rule = world.arm.execution_rule(settings.grasp_depth_m, settings.min_grip_depth_m)
    surface_z = rule.min_tcp_height_m + settings.grasp_depth_m
    turns = np.radians(np.arange(0.0, 180.0, UNSEEN_TURN_DEG))
    blobs = world.missing_depth.blobs()
    fallback = None
    for k, blob in enumerate(blobs):
        grasps = [Grasp(np.r_[blob.center_xy, surface_z], blob.angle_rad + t, blob.extent_m(blob.angle_rad + t),
                        blob.missing_share) for t in turns]
        around = _with_unseen(field, blobs[:k] + blobs[k + 1:], UNSEEN_PREGRASP_Z_M)
        choice = world.arm.choose_grasp(grasps, around, settings.grasp_depth_m, settings.min_grip_depth_m)
        choice = replace(choice, source="missing_depth", pregrasp_z_m=UNSEEN_PREGRASP_Z_M)
        if choice.executable:
            return choice
        fallback = fallback or choice
    return fallback


def _with_unseen(field: HeightField, blobs: list, height_m: float) -> HeightField:
    """``field`` with the cells of ``blobs`` (``UnseenBlob``) raised to ``height_m``: objects of unknown height."""
    if not blobs or field.heights_m is None:
        return field
    heights = field.heights_m.copy()
    for blob in blobs:
        i, j = field.grid.cell_of(blob.cells_xy).T
        heights[i, j] = np.fmax(heights[i, j], height_m)
    return replace(field, heights_m=heights)


def judge(world: PickWorld, settings: ExperimentSettings, choice: ExecutableChoice) -> Judgement | None:
    """What the simulator knows of the chosen grasp before it is executed (None without ground truth)."""
    truth = world.ground_truth
    if truth is None:
        return None
    grasp = choice.grasp
    under = truth.object_under(grasp.center_xyz[:2])
    target = _object_name(world, under)
    if not settings.judge_grasps:
        return Judgement(target)
    grasps = truth.grasps()
    why = unmatched_because(grasp.center_xyz, grasp.angle_rad, choice.opening_m, grasps, under)
    return Judgement(target, why is None, len(grasps), len(np.unique(grasps.object_index)), why)


def execute(world: PickWorld, choice: ExecutableChoice) -> tuple[GraspOutcome, Execution]:
    """Step 3: the arm executes the choice; a failure goes into the failure map."""
    grasp, grasp_map = choice.grasp, world.grasp_map
    outcome = world.arm.execute(choice)
    if not outcome.success:
        grasp_map.add_failure(grasp.center_xyz[:2])
    cell = grasp_map.spec.cell_of(grasp.center_xyz)
    observations = int(grasp_map.observation_count[tuple(cell)]) if grasp_map.spec.contains(cell) else 0
    execution = Execution(
        source=choice.source, grasp_observations=observations, candidate_rank=choice.rank, executable=choice.executable,
        opening_m=round(choice.opening_m, 4),
        wall_margin_m=round(wall_margin_m(grasp.center_xyz, world.bins.BIN_INNER_M / 2), 4),
        raised_m=round(float(outcome.depth_raised_m), 4), phase=outcome.phase,
        struck_link=outcome.struck_link or None, struck_fixture=outcome.struck_fixture or None,
        peak_fixture_force_n=round(float(outcome.peak_fixture_force_n), 1),
        held_object=_object_name(world, outcome.object_index))
    return outcome, execution


def push_target(settings: ExperimentSettings, choice: ExecutableChoice | None, history: list[dict],
                field: HeightField) -> np.ndarray | None:
    """Where ``recovery="push"`` pushes instead of executing ``choice`` (the object's xy), or None:
    at the choice when it is not executable, or when the last ``push_after_failures`` records of
    the pile (``history``) are failed grasps within ``push_failure_radius_m`` of it; with no
    choice (no cell to pick), at the highest object the map saw (``push_planning.highest_top``);
    never right after a push."""
    if settings.recovery != "push" or (history and history[-1]["reason"] == PUSHED):
        return None
    if choice is None:
        return highest_top(field)
    xy = choice.grasp.center_xyz[:2]
    if not choice.executable:
        return xy
    recent = history[-settings.push_after_failures:]
    again = len(recent) == settings.push_after_failures and all(
        is_grasp_attempt(r) and not r["success"] and r.get("grasp") is not None
        and np.linalg.norm(np.asarray(r["grasp"]["center_xyz"][:2]) - xy) <= settings.push_failure_radius_m
        for r in recent)
    return xy if again else None


def push(world: PickWorld, choice: PushChoice) -> dict:
    """The arm pushes; what the push record keeps of it (the choice, how it ended, what moved)."""
    before = world.bins.object_poses()[:, :2]
    truth = world.ground_truth
    target = None if truth is None else truth.object_under(choice.start_xy)
    outcome = world.arm.push(choice)
    moved = np.linalg.norm(world.bins.object_poses()[:, :2] - before, axis=1)
    return {**choice.to_json(), "status": outcome.status, "touched": outcome.touched,
            "target_object": _object_name(world, target),
            "target_moved_m": None if target is None else round(float(moved[target]), 4),
            "objects_moved": int(np.sum(moved > 0.01)),
            "peak_fixture_force_n": round(float(outcome.peak_fixture_force_n), 1),
            "struck_link": outcome.struck_link or None, "struck_fixture": outcome.struck_fixture or None,
            "detail": outcome.detail, "time_s": float(outcome.sim_time_s + outcome.retreat_time_s)}


def run_attempt(world: PickWorld, settings: ExperimentSettings, key: AttemptKey, video=None,
                history: list[dict] | None = None) -> AttemptRecord:
    """One attempt: reach, choose, execute (or push); its record. ``history``: the pile's records so
    far, for the push (``wants_push``) and the time a push before it adds."""
    history = history or []
    wall_start, cpu_start = time.perf_counter(), time.process_time()
    fates_before = world.bins.object_fates()
    path = reach(world, settings, video)
    field = world.arm.height_field(world.grasp_map.mean_height(), world.grasp_map.spec)
    choice, not_executed = choose(world, settings, field)
    chosen_push = None
    if settings.recovery == "push":
        target = push_target(settings, choice, history, field)
        chosen_push = None if target is None else world.arm.choose_push(field, target, settings.push_distance_m)
        if chosen_push is not None and choice is not None:  # from as high as the grasp it replaces
            chosen_push = replace(chosen_push, pregrasp_z_m=choice.pregrasp_z_m)
    pushed_before = float(history[-1]["push"]["time_s"]) if history and history[-1]["reason"] == PUSHED else 0.0
    if chosen_push is not None:
        grasp, done = (None if choice is None else choice.grasp), push(world, chosen_push)
        record = AttemptRecord(key, path, False, PUSHED, done["time_s"], 0.0,
                               None if grasp is None else float(grasp.quality),
                               None if grasp is None else float(grasp.entropy),
                               None if grasp is None else grasp_json(grasp.center_xyz, grasp.angle_rad, grasp.width_m),
                               done["detail"], push=done)
    elif not_executed is not None:
        grasp = None if choice is None else choice.grasp
        record = AttemptRecord(key, path, False, NO_GRASP, float(world.arm.sim_time_s), 0.0,
                               None if grasp is None else grasp.quality, None if grasp is None else grasp.entropy,
                               None, str(not_executed))
    else:
        grasp, judgement = choice.grasp, judge(world, settings, choice)
        outcome, execution = execute(world, choice)
        record = AttemptRecord(key, path, bool(outcome.success), str(outcome.reason),
                               float(outcome.sim_time_s) + pushed_before, float(outcome.transport_time_s),
                               float(grasp.quality), float(grasp.entropy),
                               grasp_json(grasp.center_xyz, grasp.angle_rad, grasp.width_m), outcome.detail,
                               judgement, execution, push_time_s=pushed_before)
    if video is not None:
        video.add(world.env, None)
    fates_after = world.bins.object_fates()
    delivered, escaped = fate_changes(fates_before, fates_after)
    return replace(record, delivered=tuple(delivered), escaped=escaped, moved=fate_moves(fates_before, fates_after),
                   wall_time_s=time.perf_counter() - wall_start, cpu_time_s=time.process_time() - cpu_start)


def _object_name(world: PickWorld, index: int | None) -> str | None:
    return None if index is None else world.bins.object_name(index)


def run_pile(world: PickWorld, settings: ExperimentSettings, pile: int, add_attempt, on_record=None,
             video_dir: Path | None = None) -> dict:
    """Run pile ``pile`` to its end. ``add_attempt(record_json)`` takes each attempt's record
    (``ResumableRun.add_attempt``: it writes the new ones), then ``on_record(record_json, new)``
    is called with what it returned. Returns the pile's summary."""
    bins, seed = world.bins, settings.pile_seed(pile)
    world.env.reset(seed=seed)
    world.arm.reseed(seed)
    world.grasp_map.reset(keep_failures=False)
    objects = bins.count_objects_in_bin()
    max_attempts = settings.max_attempts or 2 * max(bins.object_count, 1)
    failures, grasps, end = 0, 0, PileEnd.MAX_ATTEMPTS
    history: list[dict] = []
    video = _pile_video(settings, video_dir, pile)
    try:
        while grasps < max_attempts:
            if (in_bin := bins.count_objects_in_bin()) == 0:
                end = PileEnd.BIN_EMPTY
                break
            record = run_attempt(world, settings, AttemptKey(pile, seed, len(history), in_bin), video,
                                 history).to_json()
            history.append(record)
            new = add_attempt(record)
            if on_record is not None:
                on_record(record, new)
            if record["reason"] == PUSHED:
                continue
            grasps += 1
            if record["reason"] == NO_GRASP and not settings.attempt_unexecutable:
                end = PileEnd.NO_GRASP
                break
            failures = 0 if record["success"] else failures + 1
            if failures >= settings.max_consecutive_failures:
                end = PileEnd.CONSECUTIVE_FAILURES
                break
    finally:
        if video is not None:
            video.close()
    fates = bins.object_fates()
    return {"pile": pile, "pile_seed": seed, "objects": objects, "attempts": grasps,
            "pushes": sum(r["reason"] == PUSHED for r in history), "end": str(end),
            "objects_left": bins.count_objects_in_bin(), "picked": bins.count_objects_in_drop_bin(),
            "fate_counts": fate_counts(fates), "fates": fates, "left": left_in_bin(world, settings),
            "materials": bins.object_materials()}


def _pile_video(settings: ExperimentSettings, video_dir: Path | None, pile: int):
    if not settings.record_video or video_dir is None:
        return None
    from mvp_tasks.experiment.video import PileVideo

    return PileVideo(Path(video_dir) / f"pile{pile:03d}.mp4")


def run_experiment(world: PickWorld, settings: ExperimentSettings, output_dir: Path, config: dict | None = None,
                   progress=None) -> dict:
    """All piles of an experiment into ``output_dir``; resumes what a previous run left. Returns the summary."""
    with ResumableRun(output_dir) as run:

        def on_record(record: dict, new: bool) -> None:
            if new:
                run.write_summary(config)
            if progress is not None:
                progress(record)

        for pile in settings.pile_indices:
            if not run.is_finished(pile):
                run.finish_pile(run_pile(world, settings, pile, run.add_attempt, on_record, run.output_dir / "videos"))
                run.write_summary(config)
        return run.write_summary(config)
