"""The pick loop (Morrison et al. 2019, Sec. V): reach while observing, grasp, repeat until the bin is done.

Each attempt: reset the grid map (the failure map persists), move to the jittered start at
z_max, then at 10 Hz read a wrist frame, predict, add it to the map, ask the policy, and
follow its velocity at 0.1 m/s; when the policy stops, execute the best of the map's grasps that
the hand can execute (``arm.clearance``: it clears the walls and the observed surface). A failed
grasp goes into the failure map. A pile ends when the bin is empty, after ``max_attempts``
attempts or ``max_consecutive_failures`` failures in a row, or when no grasp reaches
``min_quality`` or none can be executed ("no_grasp").

Results are written as they happen (``results.jsonl``, one fsynced line per attempt). A run
into a folder that already holds results resumes: finished piles are skipped and a pile cut
short is replayed from its start, deterministically, without writing its recorded attempts
again, so no attempt is duplicated or lost, even after a kill in the middle of one.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from pathlib import Path

import gymnasium as gym
import numpy as np

from mvp_tasks.experiment.judge import match_ground_truth, wall_margin_m
from mvp_tasks.experiment.metrics import summarize
from mvp_tasks.experiment.observation import to_world
from mvp_tasks.experiment.results import ResultsFile, read_results, write_json_atomic
from mvp_tasks.interfaces import GraspMap, GraspPredictor, PickingArm, ViewpointPolicy
from mvp_tasks.tasks import read_wrist_frame
from mvp_tasks.tasks.ground_truth import SceneGroundTruth
from mvp_tasks.validation import check_bool, check_in_range, check_int

log = logging.getLogger(__name__)

#: Attempt-record fields that must agree when a resumed run replays a recorded attempt.
_REPLAY_FIELDS = ("success", "reason", "viewpoints")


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
    lets them); 1 executes the map's best grasp as it is. When none of them is executable the
    pile ends ("no_grasp"), unless ``attempt_unexecutable``, which executes the best one all the
    same. ``judge_grasps``: compare every executed grasp with the ground-truth grasps of the
    settled pile (``grasp_valid`` in the record; about 1 s per attempt). ``align_wrist``: while
    reaching, the camera turns about the vertical at 1 rad/s per radian of the fingers' yaw error
    to the map's best grasp (the authors' code), so the hand arrives aligned with it.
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
    min_grip_depth_m: float = 0.015
    align_wrist: bool = True
    attempt_unexecutable: bool = False
    judge_grasps: bool = False
    record_video: bool = False
    torch_threads: int = 1

    def __post_init__(self) -> None:
        for name in ("piles", "pile_start", "seed", "max_consecutive_failures", "max_reach_steps",
                     "grasp_candidates", "torch_threads"):
            check_int(f"experiment.{name}", getattr(self, name), 0 if name in ("pile_start", "seed") else 1)
        if self.max_attempts is not None and (isinstance(self.max_attempts, bool) or not isinstance(self.max_attempts, int)
                                              or self.max_attempts < 1):
            raise ValueError(f"experiment.max_attempts must be an integer >= 1 or null (2 x objects), "
                             f"got {self.max_attempts!r}")
        check_in_range("experiment.min_quality", self.min_quality, 0.0, 1.0)
        check_in_range("experiment.grasp_depth_m", self.grasp_depth_m, 0.0, 0.1, "m")
        check_in_range("experiment.min_grip_depth_m", self.min_grip_depth_m, 0.0, 0.1, "m")
        for name in ("align_wrist", "attempt_unexecutable", "judge_grasps", "record_video"):
            check_bool(f"experiment.{name}", getattr(self, name))

    @property
    def pile_indices(self) -> range:
        """The indices of the piles this run covers."""
        return range(self.pile_start, self.pile_start + self.piles)

    def pile_seed(self, pile: int) -> int:
        """The seed of pile ``pile``: every configuration of a sweep sees the same piles."""
        return int(np.random.SeedSequence([self.seed, pile]).generate_state(1)[0] % (2**31))


@dataclass
class PickWorld:
    """Everything one attempt touches: the env (``env.unwrapped`` is a ``PickBins``), the four
    plugins and the simulator's ground truth (the object under each grasp, and the judge's
    grasps)."""

    env: gym.Env
    arm: PickingArm
    predictor: GraspPredictor
    grid: GraspMap
    policy: ViewpointPolicy
    ground_truth: SceneGroundTruth | None = None


def run_attempt(world: PickWorld, settings: ExperimentSettings, video=None) -> dict:
    """One reach and grasp. Returns the attempt's record (without pile bookkeeping)."""
    arm, grid, policy = world.arm, world.grid, world.policy
    wall_start = time.perf_counter()
    grid.reset()
    arm.move_to_start()
    policy.reset(arm.camera_xyz)
    trajectory, reach_reason = [], None
    for _ in range(settings.max_reach_steps):
        camera_xyz = arm.camera_xyz
        trajectory.append(np.round(camera_xyz, 4))
        if policy.wants_observation(camera_xyz):
            frame = read_wrist_frame(world.env)
            obs = to_world(frame, world.predictor.predict(frame.depth_m, frame.K))
            grid.add_observation(obs.points_xyz, obs.quality, obs.angle_rad, obs.width_m)
            if video is not None:
                video.add(world.env, frame)
        velocity = policy.command(grid, camera_xyz)
        if velocity is None:
            break
        best = grid.best_grasp() if settings.align_wrist else None
        yaw_rate = 0.0 if best is None else arm.yaw_rate_toward(best.angle_rad)
        followed = arm.follow(np.asarray(velocity) * arm.speed_mps, yaw_rate, arm.control_period_s)
        if not followed:  # the arm cannot follow (IK, joint limits): grasp from where it stopped
            reach_reason = f"reach_stopped:{followed.reason}"
            log.info("reach stopped at %s: %s", np.round(arm.camera_xyz, 3), followed.reason)
            break
    else:
        reach_reason = "reach_timeout"
    record = {
        "viewpoints": int(policy.viewpoints),
        "trajectory": trajectory,
        "reach": reach_reason or "complete",
    }
    surface = arm.walls(grid.mean_height(), grid.spec.origin_xy, grid.spec.cell_size_m)
    choice = arm.choose_grasp(grid.grasp_candidates(settings.grasp_candidates), surface, settings.grasp_depth_m,
                              settings.min_grip_depth_m)
    unexecutable = choice is not None and not choice.executable and not settings.attempt_unexecutable
    if choice is None or choice.grasp.quality < settings.min_quality or unexecutable:
        record.update(success=False, reason="no_grasp", sim_time_s=float(arm.sim_time_s), transport_time_s=0.0,
                      quality=None if choice is None else choice.grasp.quality,
                      entropy=None if choice is None else choice.grasp.entropy, grasp=None,
                      detail=("no cell the map may pick" if choice is None else
                              "no grasp the hand can execute" if unexecutable else "no grasp of min_quality"))
    else:
        grasp = choice.grasp
        record.update(_ground_truth_fields(world, settings, grasp, choice.opening_m))
        # the arm opens to the target's width plus its margin: the opening the choice needs
        target = replace(grasp, center_xyz=grasp.center_xyz - np.array([0.0, 0.0, settings.grasp_depth_m]),
                         width_m=max(0.0, choice.opening_m - arm.grasp_width_margin_m))
        outcome = arm.execute_grasp(target, surface)
        if not outcome.success:
            grid.add_failure(grasp.center_xyz[:2])
        record.update(success=bool(outcome.success), reason=outcome.reason, sim_time_s=float(outcome.sim_time_s),
                      transport_time_s=float(outcome.transport_time_s), quality=float(grasp.quality),
                      entropy=float(grasp.entropy),
                      grasp={"center_xyz": np.round(grasp.center_xyz, 4), "angle_rad": grasp.angle_rad,
                             "width_m": grasp.width_m},
                      grasp_observations=int(grid.observation_count[_cell_of(grid, grasp)]),
                      candidate_rank=choice.rank, executable=choice.executable,
                      opening_m=round(arm.opening_for(target), 4),
                      wall_margin_m=round(wall_margin_m(grasp.center_xyz, world.env.unwrapped.BIN_INNER_M / 2), 4),
                      raised_m=round(float(outcome.depth_raised_m), 4), phase=outcome.phase,
                      struck_link=outcome.struck_link or None, struck_fixture=outcome.struck_fixture or None,
                      peak_fixture_force_n=round(float(outcome.peak_fixture_force_n), 1), detail=outcome.detail,
                      held_object=_object_name(world, outcome.object_index))
    if video is not None:
        video.add(world.env, None)
    record["wall_time_s"] = time.perf_counter() - wall_start
    return record


def _cell_of(grid, grasp) -> tuple[int, int]:
    """The grid cell (ix, iy) of a grasp the grid map gave."""
    x0, y0 = grid.spec.origin_xy
    cell = grid.spec.cell_size_m
    return (int((grasp.center_xyz[0] - x0) // cell), int((grasp.center_xyz[1] - y0) // cell))


def _object_name(world: PickWorld, index: int | None) -> str | None:
    return None if index is None else world.env.unwrapped.objects[index].name


def _ground_truth_fields(world: PickWorld, settings: ExperimentSettings, grasp, opening_m: float) -> dict:
    """What the simulator knows about a grasp before it is executed: the object under its centre
    and, with ``judge_grasps``, whether it matches a ground-truth grasp of the pile."""
    truth = world.ground_truth
    if truth is None:
        return {}
    fields = {"target_object": _object_name(world, truth.object_under(grasp.center_xyz[:2]))}
    if settings.judge_grasps:
        grasps = truth.grasps()
        match = match_ground_truth(grasp.center_xyz, grasp.angle_rad, opening_m, grasps)
        fields.update(grasp_valid=match is not None, ground_truth_grasps=len(grasps),
                      ground_truth_objects=len(np.unique(grasps.object_index)))
    return fields


def run_pile(world: PickWorld, settings: ExperimentSettings, pile: int, results: ResultsFile,
             recorded: list[dict], on_record=None, video_dir: Path | None = None) -> dict:
    """Run pile ``pile`` to its end; attempts already ``recorded`` are replayed, not written again.

    ``on_record(record, new)`` is called after every attempt (``new``: it was just written).
    """
    env = world.env.unwrapped
    seed = settings.pile_seed(pile)
    world.env.reset(seed=seed)
    world.arm.reseed(seed)
    world.grid.reset(keep_failures=False)
    objects = env.count_objects_in_bin()
    max_attempts = settings.max_attempts or 2 * max(len(env.objects), 1)
    consecutive_failures, attempt, end_reason = 0, 0, "max_attempts"
    video = None
    if settings.record_video and video_dir is not None:
        from mvp_tasks.experiment.video import PileVideo

        video = PileVideo(Path(video_dir) / f"pile{pile:03d}.mp4")
    try:
        while attempt < max_attempts:
            in_bin = env.count_objects_in_bin()
            if in_bin == 0:
                end_reason = "bin_empty"
                break
            record = {"pile": pile, "pile_seed": seed, "attempt": attempt, "objects_in_bin": in_bin}
            record.update(run_attempt(world, settings, video))
            new = attempt >= len(recorded)
            if new:
                results.append(record)
            else:
                _check_replay(recorded[attempt], record)
            if on_record is not None:
                on_record(record, new)
            attempt += 1
            if record["reason"] == "no_grasp":
                end_reason = "no_grasp"
                break
            consecutive_failures = 0 if record["success"] else consecutive_failures + 1
            if consecutive_failures >= settings.max_consecutive_failures:
                end_reason = "max_consecutive_failures"
                break
    finally:
        if video is not None:
            video.close()
    return {"pile": pile, "pile_seed": seed, "objects": objects, "attempts": attempt, "end": end_reason,
            "objects_left": env.count_objects_in_bin(), "picked": env.count_objects_in_drop_bin()}


def _check_replay(recorded: dict, replayed: dict) -> None:
    diff = {k: (recorded.get(k), replayed.get(k)) for k in _REPLAY_FIELDS if recorded.get(k) != replayed.get(k)}
    if diff:
        log.warning("pile %d attempt %d replayed differently from its record %s; the record stands",
                    recorded["pile"], recorded["attempt"], diff)


def run_experiment(world: PickWorld, settings: ExperimentSettings, output_dir: Path, config: dict | None = None,
                   progress=None) -> dict:
    """All piles of an experiment into ``output_dir``; resumes what a previous run left. Returns the summary."""
    output_dir = Path(output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    piles_path = output_dir / "piles.jsonl"
    finished = {p["pile"]: p for p in read_results(piles_path)}
    summary_path = output_dir / "summary.json"
    with ResultsFile(output_dir / "results.jsonl") as results, ResultsFile(piles_path) as piles:
        for pile in settings.pile_indices:
            if pile in finished:
                continue
            recorded = [r for r in results.records if r["pile"] == pile]

            def on_record(record: dict, new: bool) -> None:
                if new:
                    _write_summary(summary_path, results.records, piles.records, config)
                if progress is not None:
                    progress(record)

            pile_summary = run_pile(world, settings, pile, results, recorded, on_record, output_dir / "videos")
            piles.append(pile_summary)
            _write_summary(summary_path, results.records, piles.records, config)
        return _write_summary(summary_path, results.records, piles.records, config)


def _write_summary(path: Path, records: list[dict], piles: list[dict], config: dict | None) -> dict:
    summary = summarize(records) if records else {"attempts": 0}
    summary["piles_finished"] = len(piles)
    summary["objects_picked"] = int(sum(p["picked"] for p in piles))
    summary["config"] = config or {}
    write_json_atomic(path, summary)
    return summary
