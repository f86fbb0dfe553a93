"""The pile's objects as unions of convex parts: exact ray casts and height maps through the
parts' half-space form ``n . p <= d``, the geometry :mod:`.labels` draws grasps with.

numpy + trimesh only (no simulator).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import trimesh


@dataclass(frozen=True)
class BinSpec:
    """The bin the pile lies in: a square of ``inner_m`` centred at the origin, floor z = 0.

    Defaults: ClutterBin-v1's bin (``ClutterBinEnv.BIN_*``; pass them from the task, as
    scripts/make_grasp_dataset.py does, since this module does not import the simulator).
    """

    inner_m: float = 0.30
    wall_height_m: float = 0.05
    margin_m: float = 0.02  # the height map reaches this far beyond the inner square


@dataclass(frozen=True)
class Solid:
    """One object in the world: a union of P convex parts, padded to F planes each.

    ``normals`` (P, F, 3) and ``offsets`` (P, F): inside part p iff n . x <= d for all its
    planes (padding planes are n = 0, d = 1); ``triangles`` (T, 3, 3) with outward
    ``triangle_normals`` (T, 3); ``vertices`` (V, 3); ``part_bounds`` (P, 2, 3) each part's
    axis-aligned box (min, max).
    """

    normals: np.ndarray
    offsets: np.ndarray
    triangles: np.ndarray
    triangle_normals: np.ndarray
    vertices: np.ndarray
    part_bounds: np.ndarray


def pose_matrix(pose: np.ndarray) -> np.ndarray:
    """4 x 4 transform of a pose [x, y, z, qw, qx, qy, qz]."""
    p = np.asarray(pose, dtype=np.float64)
    w, x, y, z = p[3:7] / np.linalg.norm(p[3:7])
    T = np.eye(4)
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    T[:3, 3] = p[:3]
    return T


def make_solid(parts: Sequence[trimesh.Trimesh], transform: np.ndarray) -> Solid:
    """A :class:`Solid` from convex part meshes (object frame) moved by ``transform`` (4 x 4)."""
    R, t = transform[:3, :3], transform[:3, 3]
    planes, triangles, tri_normals, vertices = [], [], [], []
    for part in parts:
        v = np.asarray(part.vertices, dtype=np.float64) @ R.T + t
        tri = v[np.asarray(part.faces)]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        norm = np.linalg.norm(n, axis=1)
        ok = norm > 1e-12
        tri, n = tri[ok], n[ok] / norm[ok, None]
        d = np.einsum("ij,ij->i", n, tri[:, 0])
        flip = n @ v.mean(0) > d  # orient outwards: the centroid is inside a convex part
        n[flip], d[flip] = -n[flip], -d[flip]
        plane = np.unique(np.round(np.c_[n, d], 9), axis=0)
        planes.append(plane)
        triangles.append(tri)
        tri_normals.append(n)
        vertices.append(v)
    width = max(len(p) for p in planes)
    normals = np.zeros((len(planes), width, 3))
    offsets = np.ones((len(planes), width))
    for i, p in enumerate(planes):
        normals[i, :len(p)], offsets[i, :len(p)] = p[:, :3], p[:, 3]
    bounds = np.array([[v.min(0), v.max(0)] for v in vertices])
    return Solid(normals, offsets, np.concatenate(triangles), np.concatenate(tri_normals),
                 np.concatenate(vertices), bounds)


def inside_any_part(solid: Solid, points: np.ndarray, margin_m: float = 0.0) -> np.ndarray:
    """(K,) whether each point is inside some part by more than ``margin_m``."""
    s = np.einsum("pfj,kj->kpf", solid.normals, points) - solid.offsets[None]
    return np.any(np.max(s, axis=2) < -margin_m, axis=1)


def ray_exit(solid: Solid, origins: np.ndarray, directions: np.ndarray, gap_m: float = 5e-4
             ) -> tuple[np.ndarray, np.ndarray]:
    """Where rays starting on the solid's surface and going into it first leave the union.

    Returns (t (K,), outward normal at the exit (K, 3)); t = NaN where the ray never enters.
    Gaps between parts narrower than ``gap_m`` are bridged.
    """
    ndir = np.einsum("pfj,kj->kpf", solid.normals, directions)
    slack = solid.offsets[None] - np.einsum("pfj,kj->kpf", solid.normals, origins)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = slack / ndir
    parallel = np.abs(ndir) < 1e-12
    t_in = np.max(np.where(ndir < -1e-12, t, -np.inf), axis=2)
    t_out_all = np.where(ndir > 1e-12, t, np.inf)
    t_out = np.min(t_out_all, axis=2)
    exit_plane = np.argmin(t_out_all, axis=2)
    blocked = np.any(parallel & (slack < 0), axis=2)
    valid = (t_in <= t_out) & (t_out > 1e-7) & ~blocked
    end = np.full(len(origins), 1e-7)
    for _ in range(solid.normals.shape[0]):
        reach = np.max(np.where(valid & (t_in <= end[:, None] + gap_m), t_out, -np.inf), axis=1)
        grown = np.maximum(end, reach)
        if np.array_equal(grown, end):
            break
        end = grown
    reached = valid & (t_in <= end[:, None] + gap_m)
    part = np.argmax(np.where(reached, t_out, -np.inf), axis=1)
    k = np.arange(len(origins))
    normal = solid.normals[part, exit_plane[k, part]]
    hit = reached.any(axis=1) & np.isfinite(end) & (end > 1e-6)
    return np.where(hit, end, np.nan), normal


@dataclass(frozen=True)
class HeightMap:
    """The highest geometry over each cell of a square grid (z up), walls and floor included.

    ``top`` (H, W): the height; ``owner`` (H, W): which solid is the top (-1: floor or wall).
    Cell (i, j) covers x in x0 + [j, j + 1) * cell, y in y0 + [i, i + 1) * cell.
    Points off the grid read the border cell (the wall: the grid reaches beyond it).
    """

    top: np.ndarray
    owner: np.ndarray
    x0: float
    y0: float
    cell_m: float

    def cells(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cell indices (i, j) of points, clipped to the grid (whose border is the wall)."""
        h, w = self.top.shape
        j = np.clip(((xy[..., 0] - self.x0) * (1.0 / self.cell_m)).astype(np.int64), 0, w - 1)
        i = np.clip(((xy[..., 1] - self.y0) * (1.0 / self.cell_m)).astype(np.int64), 0, h - 1)
        return i, j


def part_heights(normals: np.ndarray, offsets: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """(K,) the top of one convex part (planes (F, 3), (F,)) above each xy; -inf off it."""
    nz = normals[:, 2]
    rest = offsets[None] - xy @ normals[:, :2].T  # inside: nz * z <= rest
    up, down, side = nz > 1e-9, nz < -1e-9, np.abs(nz) <= 1e-9
    top = np.min(rest[:, up] / nz[up], axis=1, initial=np.inf)
    bottom = np.max(rest[:, down] / nz[down], axis=1, initial=-np.inf)
    hit = np.all(rest[:, side] >= 0, axis=1) & (top >= bottom) & np.isfinite(top)
    return np.where(hit, top, -np.inf)


def scene_height_map(solids: Sequence[Solid], bin_spec: BinSpec, cell_m: float) -> HeightMap:
    """The :class:`HeightMap` of a pile: floor at 0, walls outside the bin's inner square."""
    half = bin_spec.inner_m / 2 + bin_spec.margin_m
    n = int(np.ceil(2 * half / cell_m))
    x0 = y0 = -half
    centres = x0 + (np.arange(n) + 0.5) * cell_m
    wall = (np.abs(centres)[:, None] > bin_spec.inner_m / 2) | (np.abs(centres)[None] > bin_spec.inner_m / 2)
    top = np.where(wall, bin_spec.wall_height_m, 0.0)
    owner = np.full((n, n), -1, np.int64)
    for k, solid in enumerate(solids):
        own = np.full((n, n), -np.inf)
        for p, bounds in enumerate(solid.part_bounds):
            lo = np.clip(np.floor((bounds[0, :2] - x0) / cell_m).astype(int), 0, n - 1)
            hi = np.clip(np.floor((bounds[1, :2] - x0) / cell_m).astype(int), 0, n - 1)
            jj, ii = np.meshgrid(np.arange(lo[0], hi[0] + 1), np.arange(lo[1], hi[1] + 1))
            h = part_heights(solid.normals[p], solid.offsets[p], np.c_[centres[jj.ravel()], centres[ii.ravel()]])
            own[ii, jj] = np.maximum(own[ii, jj], h.reshape(ii.shape))
        # vertices too, so that features thinner than a cell are not missed
        vj = np.floor((solid.vertices[:, 0] - x0) / cell_m).astype(int)
        vi = np.floor((solid.vertices[:, 1] - y0) / cell_m).astype(int)
        ok = (vi >= 0) & (vi < n) & (vj >= 0) & (vj < n)
        np.maximum.at(own, (vi[ok], vj[ok]), solid.vertices[ok, 2])
        higher = own > top
        owner = np.where(higher, k, owner)
        top = np.where(higher, own, top)
    return HeightMap(top, owner, x0, y0, cell_m)
