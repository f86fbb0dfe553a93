"""What an active-stereo depth camera (the D435) makes of black, transparent and specular surfaces.
numpy only.

The D435 matches a projected infrared pattern between two IR cameras. The surfaces the paper's
household set calls visually challenging defeat the matcher in ways that depend on the view
(librealsense issues #8225, #10229, #11286, #13694; Sajjan et al., ClearGrasp, ICRA 2020; Dai et
al., DREDS, ECCV 2022), which is what a second view can recover:

- **black** (IR-absorbing): the pattern's return falls with the surface's reflectance, the cosine
  of the incidence angle and the square of the range; below what the matcher needs there is no
  depth. Here a pixel keeps its depth with probability ``1 / (1 + exp(-(cos i (r_half / r)^2 - 1) / spread))``:
  half of a head-on black surface's pixels at ``r_half`` (``black_half_range_m``), more from
  closer and head-on, fewer from farther and at a slant.
- **transparent**: the pattern passes through, so the camera reports what lies behind, or
  nothing. Here a pixel is invalid with probability ``transparent_dropout``, else reads the depth
  at which its ray meets the bin floor's plane (with the sensor's noise): objects behind a
  transparent one are not seen through it.
- **specular**: near the mirror angle the pattern is reflected straight back and saturates; here
  a pixel whose surface is within ``specular_angle_deg`` of facing the camera is invalid with
  probability ``specular_dropout``; elsewhere it is seen as matte.

The numbers are this project's modelling choices: the sources say how each loss behaves, not how
large it is for a given object. They are documented in the README's sensor section.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mvp_tasks.objects.model import MATERIALS

#: The material codes of a frame's ``PixelSurfaces.material`` (indices into ``MATERIALS``).
MATTE, BLACK, TRANSPARENT, SPECULAR = (MATERIALS.index(m) for m in ("matte", "black", "transparent", "specular"))


@dataclass(frozen=True)
class PixelSurfaces:
    """What the renderer knows of each pixel of one frame beyond its depth: its surface's
    ``material`` code ((H, W) uint8, :data:`MATERIALS` order), with the camera's ``K`` (square
    pixels) and optical ``cam_to_world``, for the rays."""

    material: np.ndarray
    K: np.ndarray
    cam_to_world: np.ndarray

    @property
    def challenging(self) -> bool:
        """Whether any pixel is other than matte."""
        return bool(self.material.any())


def floor_depth(K: np.ndarray, cam_to_world: np.ndarray, rows: np.ndarray, cols: np.ndarray,
                floor_z_m: float = 0.0) -> np.ndarray:
    """The z-depth at which the rays of pixels (``rows``, ``cols``) meet the world's plane
    z = ``floor_z_m``, NaN where a ray runs parallel to it or away from it."""
    x, y = (cols - K[0, 2]) / K[0, 0], (rows - K[1, 2]) / K[1, 1]
    down = cam_to_world[2, 0] * x + cam_to_world[2, 1] * y + cam_to_world[2, 2]  # world z per camera z
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = (floor_z_m - cam_to_world[2, 3]) / down
    return np.where(depth > 0, depth, np.nan).astype(np.float32)


def incidence_cosine(depth_m: np.ndarray, K: np.ndarray, row0: int = 0, col0: int = 0) -> np.ndarray:
    """|cos| of the angle between each pixel's surface normal and its viewing ray, from a z-depth
    image (H, W) whose first pixel is (``row0``, ``col0``) of the camera's image (square pixels).

    With the ray r = ((u - cx) / f, (v - cy) / f, 1) and the point P = z r, the normal P_u x P_v is
    parallel to n = (-z_u, -z_v, z_u r_x + z_v r_y + z / f) and n . r = z / f, so
    cos = (z / f) / (|n| |r|), with z_u, z_v the depth's central differences per pixel. NaN on the
    border and next to missing depth."""
    z = np.asarray(depth_m, dtype=np.float32)
    f = np.float32(K[0, 0])
    zu = np.full(z.shape, np.nan, np.float32)
    zv = np.full(z.shape, np.nan, np.float32)
    zu[:, 1:-1] = (z[:, 2:] - z[:, :-2]) * np.float32(0.5)
    zv[1:-1, :] = (z[2:, :] - z[:-2, :]) * np.float32(0.5)
    rx, ry = _ray_slopes(K, (slice(row0, row0 + z.shape[0]), slice(col0, col0 + z.shape[1])), z.shape)
    nz = zu * rx + zv * ry + z / f
    with np.errstate(divide="ignore", invalid="ignore"):
        return (z / f) / np.sqrt((zu * zu + zv * zv + nz * nz) * (rx * rx + ry * ry + np.float32(1.0)))


def black_keep_probability(range_m: np.ndarray, cos_incidence: np.ndarray, half_range_m: float,
                           spread: float) -> np.ndarray:
    """The chance a black surface's pixel keeps its depth: the logistic ``1 / (1 + exp(-(s - 1) / spread))``
    of its relative return ``s = cos i (r_half / r)^2`` (a missing cosine counts as head-on)."""
    signal = np.nan_to_num(cos_incidence, nan=1.0) * (half_range_m / np.asarray(range_m)) ** 2
    return 1.0 / (1.0 + np.exp(-(signal - 1.0) / spread))


def _ray_slopes(K: np.ndarray, box: tuple[slice, slice], shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """The rays' x / z (1, W) and y / z (H, 1) over the pixels of ``box`` (of size ``shape``)."""
    rx = (np.arange(shape[1], dtype=np.float32) + np.float32(box[1].start - K[0, 2])) / np.float32(K[0, 0])
    ry = (np.arange(shape[0], dtype=np.float32) + np.float32(box[0].start - K[1, 2])) / np.float32(K[1, 1])
    return rx[None, :], ry[:, None]


def _box(mask: np.ndarray, margin: int = 1) -> tuple[slice, slice] | None:
    """The rows and columns spanning ``mask``'s True pixels, widened by ``margin``; None if none."""
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if len(rows) == 0:
        return None
    h, w = mask.shape
    return (slice(max(rows[0] - margin, 0), min(rows[-1] + margin + 1, h)),
            slice(max(cols[0] - margin, 0), min(cols[-1] + margin + 1, w)))


@dataclass(frozen=True)
class MaterialLosses:
    """The parameters of the model above (the ``sensor.*`` fields of the same names)."""

    black_half_range_m: float = 0.35
    black_spread: float = 0.25
    transparent_dropout: float = 0.5
    specular_angle_deg: float = 12.0
    specular_dropout: float = 0.9

    def apply(self, depth: np.ndarray, true_depth_m: np.ndarray, surfaces: PixelSurfaces, rng: np.random.Generator,
              sigma_m) -> np.ndarray:
        """``depth`` (the sensor's output so far, (H, W) float32) with each material's losses, in
        place; ``true_depth_m``: the rendered depth, for the surfaces' range and slant;
        ``sigma_m(depth)``: the sensor's depth noise, added to what a transparent pixel reads behind
        it. Draws from ``rng`` only for the pixels of non-matte surfaces, in row-major order."""
        box = _box(surfaces.material != MATTE)
        if box is None:
            return depth
        material, out, K = surfaces.material[box], depth[box], surfaces.K
        black, transparent, specular = (material == code for code in (BLACK, TRANSPARENT, SPECULAR))
        if black.any() or specular.any():
            z = true_depth_m[box]
            cos = incidence_cosine(z, K, box[0].start, box[1].start)
        if black.any():
            rx, ry = _ray_slopes(K, box, material.shape)
            keep = black_keep_probability(z * np.sqrt(1.0 + rx * rx + ry * ry), cos, self.black_half_range_m,
                                          self.black_spread)
            lost = np.zeros_like(black)
            lost[black] = rng.random(int(black.sum()), dtype=np.float32) >= keep[black]
            out[lost] = np.nan
        if specular.any():
            facing = specular & (np.nan_to_num(cos, nan=0.0) >= np.cos(np.radians(self.specular_angle_deg)))
            out[facing] = np.where(rng.random(int(facing.sum())) < self.specular_dropout, np.nan, out[facing])
        if transparent.any():
            rows, cols = np.nonzero(transparent)
            behind = floor_depth(K, surfaces.cam_to_world, rows + float(box[0].start), cols + float(box[1].start))
            noise = rng.standard_normal(behind.shape).astype(np.float32) * sigma_m(behind)
            out[transparent] = np.where(rng.random(behind.shape) < self.transparent_dropout, np.nan, behind + noise)
        return depth
