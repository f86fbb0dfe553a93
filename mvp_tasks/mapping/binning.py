"""Binning a detection's world points into the grid map's cells and histogram bins, vectorised.

The update of the grid map (Morrison et al. 2019, Sec. IV-A) adds one count per point to its
cell's quality bin and (angle, quality) bin, and its width and height to the cell's sums. This
module finds those cells and bins for a whole frame at once: ufuncs into reused buffers, one
unsigned comparison per axis for the grid's bounds, and a "trash" cell past the grid for the
points to ignore, so the update needs no boolean compaction and no loop over points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mvp_tasks.mapping.grid_maths import GridSpec


@dataclass(frozen=True)
class BinnedPoints:
    """Where each point of a frame goes. ``cell``: flat cell index (``trash`` for an ignored
    point); ``quality_bin`` and ``angle_bin``; ``width_m`` and ``height_m`` (float64) to add to
    the cell's sums; ``ignored``: how many points go to the trash; ``scratch``: a free index
    buffer of the same length for the caller."""

    cell: np.ndarray
    quality_bin: np.ndarray
    angle_bin: np.ndarray
    width_m: np.ndarray
    height_m: np.ndarray
    ignored: int
    scratch: np.ndarray


class PointBinner:
    """Bins world points for a grid of ``spec``; its buffers are reused from frame to frame.

    ``clip_outside``: False drops a point outside the grid (to the trash); True moves it to the
    nearest border cell, as the authors' ``GridWorld.pos_to_cell`` clips every cell index (so what
    the camera sees beyond the map lands on the map's outer ring). Non-finite points are dropped
    either way."""

    def __init__(self, spec: GridSpec, clip_outside: bool = False) -> None:
        self.spec = spec
        self.clip_outside = bool(clip_outside)
        n, nq, na = spec.cells, spec.quality_bins, spec.angle_bins
        #: The flat index of the extra cell that takes the ignored points.
        self.trash = n * n
        # 32-bit bin indices halve the update's memory traffic wherever they fit.
        small = (n * n + 1) * na * nq < 2**31
        self.index_dtype = np.int32 if small else np.intp
        self._unsigned_dtype = np.uint32 if small else np.uintp
        self._work = _Workspace()
        self._xyz_scale = np.array([[1.0 / spec.cell_size_m], [1.0 / spec.cell_size_m], [1.0]])

    def bin(self, pts: np.ndarray, q: np.ndarray, a: np.ndarray, w: np.ndarray) -> BinnedPoints:
        """Cells and bins of points ``pts`` (N, 3) with qualities ``q``, angles ``a`` (rad) and
        widths ``w`` (N,), all floating point. A point with any non-finite value or outside the
        grid goes to the trash (with ``clip_outside``, one outside the grid goes to its nearest
        border cell); a quality is clipped to the first or last bin and an angle
        wrapped mod pi."""
        size = pts.shape[0]
        spec = self.spec
        n, nq, na = spec.cells, spec.quality_bins, spec.angle_bins
        inv = 1.0 / spec.cell_size_m
        x0, y0 = spec.origin_xy
        ws = self._work
        # Binning runs in the maps' own precision (float32 maps stay float32); the sums and the
        # scaled points are float64. Mixed-precision ufuncs and add.at would take numpy's slow paths.
        ft = np.result_type(q.dtype, a.dtype)
        if q.dtype != ft:
            q = _cast_into(ws.take("q", size, ft), q)
        if a.dtype != ft:
            a = _cast_into(ws.take("a", size, ft), a)
        if w.dtype != np.float64:
            w = _cast_into(ws.take("w", size, np.float64), w)
        xyz = ws.take("xyz", 3 * size, np.float64).reshape(3, size)
        f = ws.take("f", size, ft)
        g = ws.take("g", size, ft)
        fz = ws.take("fz", size, np.float64)
        cell = ws.take("cell", size, self.index_dtype)
        index = ws.take("index", size, self.index_dtype)
        qb = ws.take("qb", size, self.index_dtype)
        ab = ws.take("ab", size, self.index_dtype)
        valid = ws.take("valid", size, np.bool_)
        tmp = ws.take("tmp", size, np.bool_)
        # Quick range checks on the detector's maps: NaN fails them (min and max propagate it),
        # so in-range maps are also finite and need no per-point check or clipping.
        q_in_range = bool(q.min() >= 0.0 and q.max() <= 1.0)
        a_in_range = bool(a.min() >= 0.0 and a.max() < np.pi)
        w_finite = bool(np.isfinite(w.min()) and np.isfinite(w.max()))
        # One strided read of the points (float32 ones cast on the way, exactly, which saves
        # the separate pass of a cast first), scaled to cell units: contiguous float64 rows
        # x / cell, y / cell, z from here on.
        np.multiply(pts.T, self._xyz_scale, out=xyz)
        x, y, z = xyz
        with np.errstate(invalid="ignore", over="ignore"):
            # Cell indices shifted by +1 before truncation, so that anything left of the grid
            # truncates to <= 0 and ends at <= -1, failing one unsigned comparison with n. NaN,
            # infinite and huge values convert to the most negative integer (x86) or saturate
            # (ARM), and fail it too (tests/core/test_grid_map.py checks this platform).
            x -= x0 * inv - 1.0
            y -= y0 * inv - 1.0
            if self.clip_outside:  # onto [1, n + 1) before truncation: the border cells
                finite_xy = ws.take("finite_xy", size, np.bool_)
                np.isfinite(x, out=finite_xy)
                finite_xy &= np.isfinite(y)
                hi = n + 1.0 - 1e-6
                np.clip(x, 1.0, hi, out=x)
                np.clip(y, 1.0, hi, out=y)
            np.copyto(cell, x, casting="unsafe")
            cell -= 1
            np.copyto(index, y, casting="unsafe")
            index -= 1
            np.less(cell.view(self._unsigned_dtype), n, out=valid)
            np.less(index.view(self._unsigned_dtype), n, out=tmp)
            valid &= tmp
            if self.clip_outside:
                valid &= finite_xy
            if q_in_range and a_in_range and w_finite:
                np.isfinite(z, out=tmp)
            else:
                np.add(z, q, out=fz)
                fz += a
                fz += w
                np.isfinite(fz, out=tmp)
            valid &= tmp
            cell *= n
            cell += index
            np.logical_not(valid, out=tmp)
            bad = np.flatnonzero(tmp)
            cell[bad] = self.trash
            np.multiply(q, nq, out=f)
            if q_in_range:
                np.copyto(qb, f, casting="unsafe")
                np.minimum(qb, nq - 1, out=qb)  # q = 1 belongs to the last bin
            else:  # fmax / fmin also send NaN to a valid bin (the point is dropped anyway)
                np.fmax(f, 0, out=f)
                np.fmin(f, nq - 1, out=f)
                np.copyto(qb, f, casting="unsafe")
            if a_in_range:
                np.multiply(a, na / np.pi, out=f)
                np.copyto(ab, f, casting="unsafe")
                np.minimum(ab, na - 1, out=ab)
            else:
                np.multiply(a, 1.0 / np.pi, out=f)
                np.floor(f, out=g)
                f -= g
                f *= na
                np.copyto(ab, f, casting="unsafe")
                np.clip(ab, 0, na - 1, out=ab)
        return BinnedPoints(cell, qb, ab, w, z, int(bad.size), index)


class _Workspace:
    """Reused scratch arrays, so that an update does not page-fault fresh memory each call."""

    def __init__(self) -> None:
        self._arrays: dict[str, np.ndarray] = {}

    def take(self, name: str, size: int, dtype) -> np.ndarray:
        key = f"{name}:{np.dtype(dtype).str}"
        a = self._arrays.get(key)
        if a is None or a.size < size:
            a = np.empty(size, dtype=dtype)
            self._arrays[key] = a
        return a[:size]


def _cast_into(out: np.ndarray, values: np.ndarray) -> np.ndarray:
    np.copyto(out, values, casting="unsafe")
    return out
