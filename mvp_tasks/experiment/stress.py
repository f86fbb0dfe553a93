"""Settling many seeded piles and checking the world stays sane: escapes, NaNs, speeds, penetration.

``settle_check(env, seed)`` resets a ClutterBin-v1 env to the pile of ``seed`` and reports what
the settle did (``PileReport``) and the state it left; ``summarize_stress`` turns those into the
figures ``scripts/stress.py`` prints. Pile seeds are the experiment's (``ExperimentSettings.pile_seed``),
so pile i here is pile i of every Table II row. ``run_stress`` settles them over worker
processes and writes the results as they come.
"""

from __future__ import annotations

import multiprocessing as mp
import sys
import time
from pathlib import Path

import numpy as np

#: A body moving faster than this after the settle has exploded.
EXPLODED_SPEED_MPS = 5.0


def settle_check(env, seed: int) -> dict:
    """Reset ``env`` to the pile of ``seed``; the settle's figures and the state it left."""
    env.reset(seed=int(seed))
    base = env.unwrapped
    report = base.pile_report
    poses = base.object_poses()
    speeds = np.array([float(np.linalg.norm(a.linear_velocity[0].cpu().numpy())) for a in base.objects])
    parked = poses[:, 0] > base.PARK_XYZ[0] - 0.5 if len(poses) else np.zeros(0, bool)
    outside = ~base._in_bin_mask(positions=poses[:, :3]) & ~parked if len(poses) else np.zeros(0, bool)
    names = {a._objs[0].name for a in base.objects}
    penetration = 0.0
    for contact in base.scene.get_contacts():
        if not ({contact.bodies[0].entity.name, contact.bodies[1].entity.name} & names):
            continue  # the robot resting on itself or on the floor is not the pile's business
        for point in contact.points:
            penetration = max(penetration, -float(point.separation))
    finite = bool(np.all(np.isfinite(poses))) and bool(np.all(np.isfinite(speeds)))
    return {
        "seed": int(seed),
        "objects": len(base.objects),
        "settle_steps": int(report.settle_steps),
        "settle_s": report.settle_steps / base.sim_freq,
        "respawned": len(report.respawned),
        "removed": list(report.removed),
        "outside": int(outside.sum()),
        "escaped": len(report.removed) + int(outside.sum()),
        "nan": not finite,
        "exploded": finite and bool(speeds.max(initial=0.0) > EXPLODED_SPEED_MPS),
        "max_speed_mps": float(speeds.max(initial=0.0)) if finite else float("nan"),
        "max_penetration_m": penetration,
    }


def summarize_stress(records: list[dict], wall_s: float) -> dict:
    """The stress figures over ``records`` of ``settle_check``."""
    settle = np.array([r["settle_s"] for r in records], dtype=float)
    return {
        "piles": len(records),
        "objects": int(sum(r["objects"] for r in records)),
        "escaped_objects": int(sum(r["escaped"] for r in records)),
        "piles_with_escapes": int(sum(r["escaped"] > 0 for r in records)),
        "respawned_objects": int(sum(r["respawned"] for r in records)),
        "nan_piles": int(sum(r["nan"] for r in records)),
        "exploded_piles": int(sum(r["exploded"] for r in records)),
        "settle_s_median": float(np.median(settle)) if len(settle) else float("nan"),
        "settle_s_p99": float(np.percentile(settle, 99)) if len(settle) else float("nan"),
        "max_penetration_m": float(max((r["max_penetration_m"] for r in records), default=0.0)),
        "max_speed_mps": float(np.nanmax([r["max_speed_mps"] for r in records])) if records else float("nan"),
        "wall_s": float(wall_s),
    }


def one_line(summary: dict) -> str:
    """The summary in one line."""
    return (f"{summary['piles']} piles, {summary['objects']} objects: {summary['escaped_objects']} escaped "
            f"({summary['piles_with_escapes']} piles; {summary['respawned_objects']} respawned on the way), "
            f"{summary['nan_piles']} NaN, {summary['exploded_piles']} exploded; settle {summary['settle_s_median']:.2f} s "
            f"median, {summary['settle_s_p99']:.2f} s p99; penetration <= {summary['max_penetration_m'] * 1000:.1f} mm; "
            f"{summary['wall_s']:.0f} s wall")


_env = None


def build_env(world: dict):
    """The ClutterBin-v1 env of ``world``, the ``task`` and ``objects`` groups' configs (ideal
    depth: nothing renders)."""
    from omegaconf import OmegaConf

    from mvp_tasks.experiment.app import _instantiate
    from mvp_tasks.sensors.depth import IdealDepth

    cfg = OmegaConf.create(world)
    return _instantiate(cfg, "task", object_set=_instantiate(cfg, "objects"), sensor=IdealDepth())


def _init_worker(world: dict) -> None:
    global _env
    import torch

    torch.set_num_threads(1)
    _env = build_env(world)


def _check_pile(job: tuple[int, int]) -> dict:
    pile, seed = job
    return {"pile": pile, **settle_check(_env, seed)}


def run_stress(world: dict, piles: int, seed: int, workers: int, out: Path) -> dict:
    """Settle piles 0 ... ``piles`` - 1 of ``seed`` of the ``world`` (the ``task`` and ``objects``
    groups' configs) over ``workers`` processes into ``out``
    (``piles.jsonl``, a line per pile as it comes, and ``summary.json``); a run into the same
    folder skips the piles already there. Returns the summary."""
    from mvp_tasks.experiment.results import ResultsFile, write_json_atomic
    from mvp_tasks.experiment.settings import ExperimentSettings

    settings = ExperimentSettings(seed=seed, piles=piles)
    start = time.perf_counter()
    out = Path(out)
    with ResultsFile(out / "piles.jsonl") as results:
        done = {r["pile"] for r in results.records}
        jobs = [(p, settings.pile_seed(p)) for p in settings.pile_indices if p not in done]
        if jobs:
            with mp.get_context("spawn").Pool(min(workers, len(jobs)), _init_worker, (world,)) as pool:
                for k, record in enumerate(pool.imap_unordered(_check_pile, jobs), 1):
                    results.append(record)
                    if k % 50 == 0 or k == len(jobs):
                        print(f"{len(done) + k}/{piles} piles", file=sys.stderr, flush=True)
        records = sorted((r for r in results.records if r["pile"] < piles), key=lambda r: r["pile"])
    summary = summarize_stress(records, time.perf_counter() - start)
    summary.update(seed=seed, world=world, workers=workers)
    write_json_atomic(out / "summary.json", summary)
    return summary
