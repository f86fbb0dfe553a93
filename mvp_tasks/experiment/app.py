"""The Hydra app behind ``scripts/run.py``: compose the plugins, run the experiment, draw its figures."""

from __future__ import annotations

import inspect
import logging
import sys
from pathlib import Path

import numpy as np
from hydra.utils import get_class, instantiate
from omegaconf import DictConfig, OmegaConf

log = logging.getLogger(__name__)


class ConfigError(ValueError):
    """A config value the plugins refused; raised before any simulation starts."""


def _instantiate(cfg: DictConfig, group: str, optional: dict | None = None, **runtime):
    """``cfg[group]``'s plugin; ``runtime`` objects (an env, a sensor) are passed to its
    constructor as they are (Hydra would turn dataclass instances into configs), and those of
    ``optional`` only to a constructor that names them (the ground truth to an oracle detector)."""
    try:
        if optional:
            target = get_class(cfg[group]._target_)
            accepted = inspect.signature(target).parameters
            runtime.update({k: v for k, v in optional.items() if k in accepted})
        if runtime:
            return instantiate(cfg[group], _partial_=True)(**runtime)
        return instantiate(cfg[group])
    except Exception as exc:  # hydra wraps the plugin's ValueError; surface its message
        cause = exc
        while cause.__cause__ is not None:
            cause = cause.__cause__
        raise ConfigError(f"{group}: {cause}") from exc


def detector_fov_rad(sensor, perception_cfg: DictConfig) -> float:
    """Horizontal field of view the detector sees: the centre crop of the sensor's image."""
    crop_px = min(int(perception_cfg.get("crop_size", sensor.width)), sensor.width, sensor.height)
    return float(2 * np.arctan(crop_px / 2 / sensor.K[0, 0]))


def build(cfg: DictConfig, predictor=None):
    """Every plugin from the config; the cheap ones first so bad values fail before the simulator starts.

    ``predictor``: use this grasp predictor instead of the ``perception`` group's.
    """
    import torch

    from mvp_tasks.experiment.pick_loop import PickWorld
    from mvp_tasks.mapping.missing_depth import MissingDepthMap
    from mvp_tasks.tasks.ground_truth import SceneGroundTruth

    settings = _instantiate(cfg, "experiment")
    objects = cfg.task.get("num_objects", 1)
    if isinstance(objects, bool) or not isinstance(objects, int) or objects < 1:
        raise ConfigError(f"task.num_objects must be an integer >= 1 for an experiment (a pile needs an object "
                          f"to pick), got {objects!r}")
    torch.set_num_threads(settings.torch_threads)
    sensor = _instantiate(cfg, "sensor")
    extra = {}
    if "fov_rad" in cfg.controller and cfg.controller.fov_rad is None:
        extra["fov_rad"] = detector_fov_rad(sensor, cfg.perception)
    policy = _instantiate(cfg, "controller", **extra)
    grasp_map = _instantiate(cfg, "map")
    object_set = _instantiate(cfg, "objects")
    truth = SceneGroundTruth(None, seed=settings.seed)
    predictor = predictor or _instantiate(cfg, "perception", optional={"ground_truth": truth})
    env = _instantiate(cfg, "task", object_set=object_set, sensor=sensor)
    truth.attach(env)
    arm = _instantiate(cfg, "arm", env=env)
    truth.use_rule(arm.execution_rule(settings.grasp_depth_m, settings.min_grip_depth_m))
    missing_depth = (MissingDepthMap(grasp_map.spec, inner_half_m=env.unwrapped.BIN_INNER_M / 2)
                     if settings.grasp_missing_depth else None)
    world = PickWorld(env=env, bins=env.unwrapped, camera=env.unwrapped, arm=arm, predictor=predictor,
                      grasp_map=grasp_map, policy=policy, ground_truth=truth, missing_depth=missing_depth)
    return world, settings


def run(cfg: DictConfig) -> dict:
    """Run the configured experiment into Hydra's output folder; returns its summary."""
    from tqdm import tqdm

    from mvp_tasks.experiment.figures import plot_run
    from mvp_tasks.experiment.pick_loop import run_experiment

    output_dir = Path(cfg.output_dir)
    try:
        world, settings = build(cfg)
    except ConfigError as exc:
        log.error("%s", exc)
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None

    bar = tqdm(desc=f"{cfg.controller._target_.rsplit('.', 1)[-1]}", unit="attempt", dynamic_ncols=True)
    counts = {"n": 0, "ok": 0}

    def progress(record: dict) -> None:
        counts["n"] += 1
        counts["ok"] += bool(record["success"])
        bar.update(1)
        bar.set_postfix(pile=record["pile"], left=record["objects_in_bin"] - bool(record["success"]),
                        success=f"{counts['ok'] / counts['n']:.0%}")

    config = OmegaConf.to_container(cfg, resolve=True)
    try:
        summary = run_experiment(world, settings, output_dir, config=config, progress=progress)
    finally:
        bar.close()
        world.env.close()
    plot_run(output_dir)
    log.info("%d attempts, success %.1f %%, mean time %.2f s, MPPH %.0f, views %.1f -> %s",
             summary.get("attempts", 0), 100 * summary.get("success_rate", float("nan")),
             summary.get("mean_time_s", float("nan")), summary.get("mpph", float("nan")),
             summary.get("mean_viewpoints", float("nan")), output_dir)
    return summary
