"""Render a GG-CNN training set from ClutterBin-v1 piles, labelled from object geometry.

    OMP_NUM_THREADS=1 python scripts/make_grasp_dataset.py out=data/grasps_v1 piles=240 \
        views_per_pile=20 seed=0          # 4800 images, ~7 min on one core, 1.2 GB

For each pile (``env.reset(seed=first_pile_seed + i)``) the collision-free top-down antipodal
grasps are found once from the settled object meshes (:mod:`mvp_tasks.perception.train.labels`);
then (:mod:`mvp_tasks.perception.train.rendering`) the wrist camera is moved by IK to ``views_per_pile`` random viewpoints (height
uniform in [z_min, z_max], optical centre anywhere over the bin, random yaw, looking straight
down), the depth is rendered through the sensor model, the centre 300 x 300 crop (GG-CNN's
pre-processing crop, no resize) is kept, and every grasp whose centre lands in the crop and
is not occluded is projected into it in GG-CNN's conventions (see the labels module).

Output, in ``out``: one compressed shard per ``shard_size`` piles, ``shard_NNNNN.npz``, in
the format of :mod:`mvp_tasks.perception.train.dataset` (``depth_m``, ``grasps``,
``metadata_json``) plus ``pile_seed`` (N,) int64 and ``camera_height_m`` (N,) float32 per
image; each shard is written to a temporary name and renamed when complete. ``meta.json``
holds the recipe, counts and timings. The same arguments give the same arrays.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from dataclasses import asdict
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from omegaconf import OmegaConf

from mvp_tasks.cli import run_tool
from mvp_tasks.datatypes import ExecutionRule
from mvp_tasks.perception.preprocessing import centre_crop
from mvp_tasks.perception.train.dataset import SHARD_FORMAT, GraspShard
from mvp_tasks.perception.train.labels import LabelConfig
from mvp_tasks.perception.train.rendering import HEIGHT_DENSITIES, ViewSampling, render_pile
from mvp_tasks.perception.train.solids import BinSpec
from mvp_tasks.validation import (
    check_bool,
    check_choice,
    check_in_range,
    check_int,
    check_nonnegative,
)

CROP_SIZE = 300


def parse_args(cfg) -> SimpleNamespace:
    """The tool's config, checked: a namespace of its keys (``out`` a Path)."""
    args = SimpleNamespace(**OmegaConf.to_container(cfg, resolve=True))
    args.out = Path(args.out)
    for name in ("piles", "views_per_pile", "shard_size", "threads"):
        check_int(name, getattr(args, name), 1)
    check_int("seed", args.seed, 0)
    check_int("first_pile_seed", args.first_pile_seed, 0)
    check_int("num_objects", args.num_objects, 1)
    check_in_range("num_objects", args.num_objects, 1, 60)
    check_choice("sensor", args.sensor, ("d435", "ideal"))
    check_in_range("max_height_m", args.max_height_m, 0.1, 0.8, "m")
    check_in_range("min_height_m", args.min_height_m, 0.1, args.max_height_m, "m")
    check_choice("height_density", args.height_density, HEIGHT_DENSITIES)
    check_nonnegative("xy_margin_m", args.xy_margin_m)
    check_in_range("max_yaw_deg", args.max_yaw_deg, 0.0, 180.0, "deg")
    check_nonnegative("occlusion_tolerance_m", args.occlusion_tolerance_m)
    check_bool("resume", args.resume)
    check_bool("progress", args.progress)
    return args


def write_shard_atomic(path: Path, depth_m: np.ndarray, grasps: np.ndarray, pile_seed: np.ndarray,
                       camera_height_m: np.ndarray, metadata: dict) -> None:
    """A shard in :mod:`mvp_tasks.perception.train.dataset`'s format plus the per-image arrays
    ``pile_seed`` and ``camera_height_m``, written under a temporary name then renamed."""
    shard = GraspShard(depth_m.astype(np.float32), grasps.astype(np.float32).reshape(-1, 6), metadata)
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")  # not *.npz: readers never see it
    meta = {"format": SHARD_FORMAT, **shard.metadata}
    with open(tmp, "wb") as f:
        np.savez_compressed(f, depth_m=shard.depth_m, grasps=shard.grasps,
                            metadata_json=np.array(json.dumps(meta, sort_keys=True)),
                            pile_seed=np.asarray(pile_seed, np.int64),
                            camera_height_m=np.asarray(camera_height_m, np.float32))
    tmp.replace(path)


def recipe(args: SimpleNamespace, config: LabelConfig, bin_spec: BinSpec, rule: ExecutionRule) -> dict:
    return {"generator": "scripts/make_grasp_dataset.py", "task": "ClutterBin-v1", "sensor": args.sensor,
            "num_objects": args.num_objects, "piles": args.piles, "views_per_pile": args.views_per_pile,
            "first_pile_seed": args.first_pile_seed, "camera_height_m": [args.min_height_m, args.max_height_m],
            "height_density": args.height_density,
            "xy_margin_m": args.xy_margin_m, "max_yaw_deg": args.max_yaw_deg,
            "occlusion_tolerance_m": args.occlusion_tolerance_m, "crop_size_px": CROP_SIZE,
            "labels": asdict(config), "execution_rule": asdict(rule), "bin": asdict(bin_spec)}


def main(argv: list[str] | None = None) -> int:
    def run(cfg) -> int:
        make_dataset(cfg)
        return 0

    return run_tool("make_grasp_dataset", __doc__, run, argv)


def make_dataset(cfg) -> dict:
    """Render the dataset the config describes; returns what ``meta.json`` holds."""
    args = parse_args(cfg)
    import gymnasium as gym
    import torch
    from tqdm import tqdm

    import mvp_tasks.tasks  # noqa: F401  (registers ClutterBin-v1)
    from mvp_tasks.sensors.depth import D435Depth, IdealDepth
    from mvp_tasks.tasks import ClutterBinEnv

    torch.set_num_threads(args.threads)
    try:
        import cv2
        cv2.setNumThreads(args.threads)
    except ImportError:
        pass
    start = time.perf_counter()
    sensor = D435Depth() if args.sensor == "d435" else IdealDepth()
    env = gym.make("ClutterBin-v1", sensor=sensor, num_objects=args.num_objects)
    config, rule = LabelConfig(), ExecutionRule()
    bin_spec = BinSpec(inner_m=ClutterBinEnv.BIN_INNER_M, wall_height_m=ClutterBinEnv.BIN_WALL_HEIGHT_M)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    the_recipe = recipe(args, config, bin_spec, rule)
    views = ViewSampling(args.views_per_pile, args.seed, args.min_height_m, args.max_height_m, args.xy_margin_m,
                         args.max_yaw_deg, args.occlusion_tolerance_m, CROP_SIZE, args.height_density)
    crop = centre_crop((sensor.height, sensor.width), CROP_SIZE, CROP_SIZE)
    timing = {"reset_s": 0.0, "labels_s": 0.0, "render_s": 0.0, "write_s": 0.0}
    shards, skipped = [], []
    n_shards = -(-args.piles // args.shard_size)
    bar = tqdm(total=args.piles, unit="pile", disable=not args.progress, file=sys.stderr)
    for s in range(n_shards):
        seeds = [args.first_pile_seed + i for i in range(s * args.shard_size,
                                                         min((s + 1) * args.shard_size, args.piles))]
        path = out / f"shard_{s:05d}.npz"
        if args.resume and path.exists():
            skipped.append(path.name)
            bar.update(len(seeds))
            continue
        piles = []
        for pile_seed in seeds:
            piles.append(render_pile(env, pile_seed, views, config, bin_spec, timing, rule))
            bar.update(1)
        depth = np.concatenate([p["depth_m"] for p in piles])
        per_image = [r for p in piles for r in p["rows"]]
        grasps = np.concatenate([np.c_[np.full(len(r), i), r] for i, r in enumerate(per_image)]).reshape(-1, 6)
        pile_seed = np.repeat(seeds, [len(p["depth_m"]) for p in piles])
        heights = np.concatenate([p["camera_height_m"] for p in piles])
        metadata = {"seed": args.seed, "recipe": the_recipe, "pile_seeds": seeds, "shard_index": s,
                    "crop": {"row0": crop.row0, "col0": crop.col0, "size": CROP_SIZE},
                    "K": sensor.K.tolist(), "image_shape": [sensor.height, sensor.width]}
        t = time.perf_counter()
        write_shard_atomic(path, depth, grasps, pile_seed, heights, metadata)
        timing["write_s"] += time.perf_counter() - t
        counts = [len(r) for r in per_image]
        shards.append({"file": path.name, "pile_seeds": seeds, "images": len(depth), "grasps": int(sum(counts)),
                       "grasps_per_image": counts, "world_grasps": [p["world_grasps"] for p in piles],
                       "objects": [p["objects"] for p in piles],
                       "objects_with_grasps": [p["objects_with_grasps"] for p in piles],
                       "ik_failures": int(sum(p["ik_failures"] for p in piles))})
        bar.set_postfix(grasps_per_image=f"{np.mean(counts):.1f}")
        _write_meta(out, args, the_recipe, shards, skipped, timing, start, done=False)
    bar.close()
    env.close()
    if shards:
        write_preview(out / shards[0]["file"], out / "preview.png")
    return _write_meta(out, args, the_recipe, shards, skipped, timing, start, done=True)


def write_preview(shard_path: Path, png_path: Path, images: int = 3) -> None:
    """Depth crops of one shard (near: light, no depth: cyan) with their grasp rectangles drawn
    (the jaws, where the fingers sit, in red) above the GG-CNN quality targets drawn from
    them, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mvp_tasks.perception.train.dataset import read_shard
    from mvp_tasks.perception.train.targets import GraspRect, draw_targets

    shard = read_shard(shard_path)
    counts = np.bincount(shard.grasps[:, 0].astype(int), minlength=shard.num_images)
    chosen = np.argsort(-counts, kind="stable")[:images]
    fig, axes = plt.subplots(2, len(chosen), figsize=(5 * len(chosen), 10), squeeze=False)
    for k, i in enumerate(sorted(chosen)):
        rows = shard.grasps_of(int(i))
        ax = axes[0, k]
        cmap = plt.get_cmap("gray_r").with_extremes(bad="tab:cyan")  # no depth (NaN): cyan
        ax.imshow(np.ma.masked_invalid(shard.depth_m[i]), cmap=cmap)
        for row in rows:
            rect = GraspRect.from_row(row)
            c = rect.corners()  # (row, col): edges 0-1 and 2-3 run along the finger axis
            ax.plot(c[[0, 1, 2, 3, 0], 1], c[[0, 1, 2, 3, 0], 0], "-", color="tab:blue", lw=0.5)
            ax.plot(c[[1, 2], 1], c[[1, 2], 0], "-", color="tab:red", lw=1.0)
            ax.plot(c[[3, 0], 1], c[[3, 0], 0], "-", color="tab:red", lw=1.0)
        ax.set_xlim(-0.5, shard.image_size - 0.5)
        ax.set_ylim(shard.image_size - 0.5, -0.5)
        ax.set_title(f"{shard_path.name} image {i}: {len(rows)} grasps")
        axes[1, k].imshow(draw_targets(rows, shard.depth_m[i].shape).quality, cmap="viridis")
        axes[1, k].set_title("GG-CNN quality target")
    for ax in axes.ravel():
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(png_path, dpi=80)
    plt.close(fig)


def _write_meta(out: Path, args, the_recipe: dict, shards: list, skipped: list, timing: dict, start: float,
                done: bool) -> dict:
    counts = [c for s in shards for c in s["grasps_per_image"]]
    piles = sum(len(s["pile_seeds"]) for s in shards)
    meta = {"args": {k: str(v) if isinstance(v, Path) else v for k, v in vars(args).items()},
            "seed": args.seed, "recipe": the_recipe, "complete": done,
            "counts": {"shards": len(shards), "piles": piles, "images": len(counts), "grasps": int(sum(counts)),
                       "grasps_per_image_mean": float(np.mean(counts)) if counts else 0.0,
                       "images_without_grasps": int(sum(c == 0 for c in counts)),
                       "skipped_existing_shards": skipped},
            "timing_s": {**{k: round(v, 2) for k, v in timing.items()},
                         "total_s": round(time.perf_counter() - start, 2),
                         "per_pile_s": round((time.perf_counter() - start) / max(piles, 1), 3)},
            "host": {"python": platform.python_version(), "numpy": np.__version__,
                     "omp_num_threads": os.environ.get("OMP_NUM_THREADS")},
            "shards": shards}
    tmp = out / ".meta.json.tmp"
    tmp.write_text(json.dumps(meta, indent=1))
    tmp.replace(out / "meta.json")
    return meta


if __name__ == "__main__":
    raise SystemExit(main())
