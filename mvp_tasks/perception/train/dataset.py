"""Grasp-dataset shards and the torch Dataset that turns them into GG-CNN targets.

A shard is one compressed ``.npz`` (``numpy.savez_compressed``) holding

- ``depth_m``: (N, S, S) float32, metres, NaN where invalid, already centre-cropped and
  resized to the network input size S (300): the output of steps 1 and 3 of GG-CNN's
  pre-processing (:func:`~mvp_tasks.perception.preprocessing.preprocess_depth`) with the
  inpainting left to the loader, so the raw holes are kept;
- ``grasps``: (M, 6) float32 rows [image_index, center_row, center_col, angle_rad,
  width_px, length_px] in those S x S pixels, in the conventions of
  :mod:`~mvp_tasks.perception.train.targets` (angle of the finger axis from +col towards -row,
  [0, pi); width = opening along the finger axis; length = jaw size);
- ``metadata_json``: a JSON object (a 0-d string array) with at least ``seed`` and
  ``recipe`` (how the data were made), and anything else the generator wants to keep
  (camera, crop_size, scene ids, ...).

A shard should hold whole scenes (piles) only: train/validation splits are by shard, so
held-out piles are never seen in training (:func:`split_shards`).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset

from mvp_tasks.perception.preprocessing import (
    WIDTH_SCALE_PX,
    inpaint_depth,
    invalid_mask,
    normalise_depth,
)
from mvp_tasks.perception.train.targets import GraspRect, draw_targets

SHARD_FORMAT = "mvp_tasks.grasp-shard/1"
GRASP_ROW = ("image_index", "center_row", "center_col", "angle_rad", "width_px", "length_px")


@dataclass(frozen=True)
class GraspShard:
    """The contents of one shard (see the module docstring)."""

    depth_m: np.ndarray
    grasps: np.ndarray
    metadata: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        d, g = self.depth_m, self.grasps
        if d.ndim != 3 or d.shape[1] != d.shape[2] or d.dtype != np.float32:
            raise ValueError(f"GraspShard.depth_m must be (N, S, S) float32, got shape "
                             f"{d.shape} dtype {d.dtype}")
        if g.ndim != 2 or g.shape[1] != len(GRASP_ROW) or g.dtype != np.float32:
            raise ValueError(f"GraspShard.grasps must be (M, {len(GRASP_ROW)}) float32 rows "
                             f"{list(GRASP_ROW)}, got shape {g.shape} dtype {g.dtype}")
        if len(g):
            idx = g[:, 0]
            if np.any(idx != np.round(idx)) or idx.min() < 0 or idx.max() >= len(d):
                raise ValueError(f"GraspShard.grasps[:, 0] must be image indices in [0, {len(d)}), "
                                 f"got range [{idx.min()}, {idx.max()}]")
            if not np.all(np.isfinite(g)) or np.any(g[:, 4:] <= 0):
                raise ValueError("GraspShard.grasps must be finite with width_px, length_px > 0")
        for key in ("seed", "recipe"):
            if key not in self.metadata:
                raise ValueError(f"GraspShard.metadata must have {key!r}, got keys "
                                 f"{sorted(self.metadata)}")

    @property
    def num_images(self) -> int:
        return len(self.depth_m)

    @property
    def image_size(self) -> int:
        return int(self.depth_m.shape[1])

    def grasps_of(self, image_index: int) -> np.ndarray:
        """(k, 5) grasps [center_row, center_col, angle_rad, width_px, length_px] of one image."""
        return self.grasps[self.grasps[:, 0] == image_index, 1:]


def write_shard(path: str | Path, depth_m: np.ndarray, grasps: np.ndarray, metadata: dict) -> Path:
    """Validate and write a compressed shard; returns its path."""
    shard = GraspShard(np.asarray(depth_m, np.float32), np.asarray(grasps, np.float32).reshape(-1, 6),
                       dict(metadata))
    path = Path(path)
    if path.suffix != ".npz":
        raise ValueError(f"write_shard: path must end in .npz, got {str(path)!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {"format": SHARD_FORMAT, **shard.metadata}
    np.savez_compressed(path, depth_m=shard.depth_m, grasps=shard.grasps,
                        metadata_json=np.array(json.dumps(meta, sort_keys=True)))
    return path


def read_shard(path: str | Path) -> GraspShard:
    """Read and validate a shard written by :func:`write_shard`."""
    with np.load(Path(path), allow_pickle=False) as data:
        missing = {"depth_m", "grasps", "metadata_json"} - set(data.files)
        if missing:
            raise ValueError(f"{path}: not a grasp shard, missing arrays {sorted(missing)}")
        return GraspShard(data["depth_m"], data["grasps"], json.loads(str(data["metadata_json"])))


def list_shards(folder: str | Path) -> list[Path]:
    """The ``*.npz`` shards in ``folder`` (sorted by name)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"shard folder not found: {folder}")
    return sorted(folder.glob("*.npz"))


def split_shards(paths: Sequence[Path], val_fraction: float, seed: int
                 ) -> tuple[list[Path], list[Path]]:
    """Seeded shard-level split: whole shards (scenes) go to validation, at least one each."""
    paths = sorted(Path(p) for p in paths)
    if not 0.0 < val_fraction < 1.0:
        raise ValueError(f"val_fraction must be in (0, 1), got {val_fraction!r}")
    if len(paths) < 2:
        raise ValueError(f"need at least 2 shards to hold some out by scene, got {len(paths)}")
    order = np.random.default_rng(seed).permutation(len(paths))
    n_val = min(max(1, int(round(val_fraction * len(paths)))), len(paths) - 1)
    val = sorted(paths[i] for i in order[:n_val])
    train = sorted(paths[i] for i in order[n_val:])
    return train, val


def dihedral_transform(depth: np.ndarray, grasps: np.ndarray, k: int, flip: bool
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Rotate a square image and its grasps (k, 5) by k x 90 degrees (as displayed,
    counter-clockwise), after a left-right flip if ``flip``; exact, no interpolation."""
    s = depth.shape[0]
    g = np.array(grasps, dtype=np.float64).reshape(-1, 5)
    if flip:
        depth = depth[:, ::-1]
        g[:, 1] = s - 1 - g[:, 1]
        g[:, 2] = np.pi - g[:, 2]
    for _ in range(k % 4):
        depth = np.rot90(depth)
        r, c = g[:, 0].copy(), g[:, 1].copy()
        g[:, 0], g[:, 1] = s - 1 - c, r
        g[:, 2] = g[:, 2] + np.pi / 2
    g[:, 2] = np.mod(g[:, 2], np.pi)
    return np.ascontiguousarray(depth), g


class GraspShardDataset(Dataset):
    """(input (1, S, S), targets (4, S, S)) float32 tensors from a list of shards.

    Input: the shard depth inpainted and normalised exactly as at inference; targets:
    :func:`~mvp_tasks.perception.train.targets.draw_targets` (Q, cos 2phi, sin 2phi, width/150).
    With ``augment`` each sample gets one of the 8 exact rotations/flips, drawn from
    (seed, epoch, index) so runs are reproducible; call :meth:`set_epoch` each epoch.
    All shards are held in memory (0.36 MB per 300 x 300 image).
    """

    def __init__(self, paths: Sequence[str | Path], augment: bool = False, seed: int = 0,
                 width_scale_px: float = WIDTH_SCALE_PX) -> None:
        if not paths:
            raise ValueError("GraspShardDataset: no shards given")
        shards = [read_shard(p) for p in paths]
        sizes = {s.image_size for s in shards}
        if len(sizes) != 1:
            raise ValueError(f"GraspShardDataset: shards have different image sizes {sorted(sizes)}")
        self.image_size = sizes.pop()
        self.depth_m = np.concatenate([s.depth_m for s in shards])
        self._grasps: list[np.ndarray] = [s.grasps_of(i) for s in shards
                                          for i in range(s.num_images)]
        self.metadata = [s.metadata for s in shards]
        self._shard_of = np.repeat(np.arange(len(shards)), [s.num_images for s in shards])
        self.augment, self.seed, self.epoch = augment, int(seed), 0
        self.width_scale_px = width_scale_px

    def __len__(self) -> int:
        return len(self.depth_m)

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def grasps(self, index: int) -> np.ndarray:
        """(k, 5) labelled grasps of image ``index``, unaugmented."""
        return self._grasps[index]

    def labels(self, index: int) -> list[GraspRect]:
        """The labelled grasps of image ``index`` as rectangles, unaugmented."""
        return [GraspRect.from_row(g) for g in self._grasps[index]]

    def _jaw_focal(self, index: int) -> tuple[float, float] | None:
        """(the recipe's jaw in metres, the focal length in shard pixels) of image ``index``'s
        shard, or None where it does not record them."""
        meta = self.metadata[self._shard_of[index]]
        try:
            return (float(meta["recipe"]["labels"]["jaw_length_m"]),
                    float(meta["K"][0][0]) * self.image_size / float(meta["crop"]["size"]))
        except (KeyError, TypeError, IndexError):
            return None

    def knows_gripper_jaw(self, index: int) -> bool:
        """Whether :meth:`gripper_jaw_px` can draw the jaw in image ``index``."""
        return self._jaw_focal(index) is not None

    def gripper_jaw_px(self, index: int, row: float, col: float) -> float | None:
        """The gripper's jaw in pixels at pixel (row, col) of image ``index``, drawn as the
        labels draw theirs: ``jaw_length_m * f / z``, with z the depth there (inpainted, as
        the network saw it, where the sensor gave none) and f the focal length in shard pixels. None when the shard does not record its camera
        (``K``, ``crop``) and the recipe's ``labels.jaw_length_m``
        (scripts/make_grasp_dataset.py does)."""
        jaw = self._jaw_focal(index)
        if jaw is None:
            return None
        jaw_m, f_px = jaw
        r = int(np.clip(round(row), 0, self.image_size - 1))
        c = int(np.clip(round(col), 0, self.image_size - 1))
        z = self.depth_m[index, r, c]
        if invalid_mask(z):  # a hole: only then is the image inpainted
            z = inpaint_depth(self.depth_m[index])[r, c]
        return jaw_m * f_px / float(z)

    def network_input(self, index: int) -> np.ndarray:
        """(S, S) normalised input of image ``index``, unaugmented."""
        return normalise_depth(inpaint_depth(self.depth_m[index]))

    def __getitem__(self, index: int) -> tuple[torch.Tensor, torch.Tensor]:
        depth, grasps = self.depth_m[index], self._grasps[index]
        if self.augment:
            rng = np.random.default_rng((self.seed, self.epoch, int(index)))
            depth, grasps = dihedral_transform(depth, grasps, int(rng.integers(4)),
                                               bool(rng.integers(2)))
        x = normalise_depth(inpaint_depth(depth))
        y = draw_targets(grasps, depth.shape, self.width_scale_px).stack()
        return torch.from_numpy(x[None]), torch.from_numpy(y)
