"""The grid map M of Multi-View Picking (Morrison, Corke, Leitner, ICRA 2019, Sec. IV-A).

Every world point of every grasp detection falls into one square cell of a 2D grid over the
bin. A cell keeps the joint histogram ``m`` of (grasp angle, grasp quality) observations
(``N_phi x N_q`` bins), the quality histogram ``q`` (``m`` summed over the angles), the number
of observations and running sums of the grasp width and of the observed surface height.
From those the map gives each cell's mean quality, axial mean angle, mean width, mean height
and quality entropy; the viewpoint policies in ``mvp_tasks.planning`` read the entropy and
``best_grasp()``.

Conventions: world frame z up, metres; arrays are indexed ``[ix, iy]`` with ``ix`` along world
x and ``iy`` along world y; cell ``(ix, iy)`` covers
``[x0 + ix * cell, x0 + (ix + 1) * cell) x [y0 + iy * cell, ...)`` with ``(x0, y0)`` the grid's
lower corner. numpy only: no simulator import.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from mvp_tasks.interfaces import Grasp
from mvp_tasks.mapping.grid_maths import GridSpec, axial_mean_rad, halve_direction, quality_entropy
from mvp_tasks.validation import (
    check_choice,
    check_fraction,
    check_int,
    check_nonnegative,
    check_positive,
)

#: How ``GridMap.best_grasp`` ranks cells (see ``GridMap``).
SELECTIONS = ("observed", "prior")

__all__ = [
    "SELECTIONS",
    "GridMap",
    "GridSpec",
    "axial_mean_rad",
    "quality_entropy",
]


class GridMap:
    """The grid map M: per-cell histograms of grasp observations (Morrison et al. 2019, Sec. IV-A).

    ``GridMap(spec)`` makes a J x K map whose joint bins all start at ``spec.prior_count``.
    ``edge_cells``: rings of cells along the border that ``best_grasp`` never picks (the
    authors' code: 1; the map reaches 2 cm, 4 cells, past the 0.30 m bin's inner walls).
    ``failure_sigma_m``, ``failure_decay`` and ``failure_gain``: ``add_failure`` sets the failure
    map to ``failure_decay`` x itself + ``failure_gain`` x a Gaussian of that standard deviation,
    peak 1 at the failed grasp's cell and truncated at 3 sigma (the authors' code: 0.5, 0.5 and
    7.5 mm); ``best_grasp`` ranks cells by their mean quality minus the failure map, clipped to
    [0, 1]. ``ignored_points``: points dropped by ``add_observation`` since ``reset``.

    Which cells ``best_grasp`` and ``grasp_candidates`` may pick, and how they rank them:
    ``selection="observed"`` ranks by the mean quality of the cell's observations alone (the
    paper's Eq. 2, no prior) among cells with at least ``min_observations`` observations and a
    mean width of at least ``min_width_m``, so that a cell seen by a few floor pixels, whose
    prior-included mean sits near the prior's 0.5, never wins; ``selection="prior"`` ranks by
    the prior-included mean over every observed cell, as the authors' code does. The entropy
    keeps the prior either way.
    """

    def __init__(
        self,
        spec: GridSpec | None = None,
        edge_cells: int = 1,
        failure_sigma_m: float = 0.0075,
        failure_decay: float = 0.5,
        failure_gain: float = 0.5,
        selection: str = "observed",
        min_observations: int = 5,
        min_width_m: float = 0.005,
    ) -> None:
        spec = GridSpec() if spec is None else spec
        if not isinstance(spec, GridSpec):
            raise TypeError(f"GridMap.spec must be a GridSpec, got {type(spec).__name__}")
        self.spec = spec
        n = spec.cells
        self.edge_cells = check_int("GridMap.edge_cells", edge_cells, 0)
        if 2 * self.edge_cells >= n:
            raise ValueError(
                f"GridMap.edge_cells must leave cells to pick from: need 2 * edge_cells < {n}, "
                f"got edge_cells={edge_cells!r}"
            )
        self.failure_sigma_m = check_positive("GridMap.failure_sigma_m", failure_sigma_m)
        self.failure_decay = check_fraction("GridMap.failure_decay", failure_decay, low_open=False)
        self.failure_gain = check_nonnegative("GridMap.failure_gain", failure_gain)
        self.selection = check_choice("GridMap.selection", selection, SELECTIONS)
        self.min_observations = check_int("GridMap.min_observations", min_observations, 1)
        self.min_width_m = check_nonnegative("GridMap.min_width_m", min_width_m)

        nq, na = spec.quality_bins, spec.angle_bins
        # Observed counts only (the prior is added when read). One extra "trash" cell at flat
        # index n * n takes the ignored points, so the update needs no boolean compaction.
        self._trash = n * n
        # 32-bit bin indices halve the update's memory traffic wherever they fit.
        small = (n * n + 1) * na * nq < 2**31
        self._index_dtype = np.int32 if small else np.intp
        self._unsigned_dtype = np.uint32 if small else np.uintp
        self._q_buf = np.zeros((n * n + 1) * nq)
        self._j_buf = np.zeros((n * n + 1) * na * nq)
        self._q_obs = self._q_buf[: n * n * nq].reshape(n, n, nq)
        self._j_obs = self._j_buf[: n * n * na * nq].reshape(n, n, na, nq)
        self._w_buf = np.zeros(n * n + 1)
        self._h_buf = np.zeros(n * n + 1)
        self._width_sum = self._w_buf[: n * n]
        self._height_sum = self._h_buf[: n * n]
        self._failure = np.zeros((n, n))
        self._qvalues = spec.quality_values()
        self._count_basis = np.stack([np.ones(nq), self._qvalues], axis=1)  # (N_q, 2)
        self._avalues = spec.angle_values_rad()
        self._xs, self._ys = spec.cell_centers_m()
        self._work = _Workspace()
        self._xyz_scale = np.array([[1.0 / spec.cell_size_m], [1.0 / spec.cell_size_m], [1.0]])
        self._version = 0
        self._cache: dict[str, tuple[int, object]] = {}
        self.ignored_points = 0

    # ------------------------------------------------------------------ state
    def reset(self, keep_failures: bool = True) -> None:
        """Forget every observation (a new attempt). The failure map persists unless
        ``keep_failures`` is False (a new pile)."""
        for a in (self._q_buf, self._j_buf, self._w_buf, self._h_buf):
            a.fill(0.0)
        self.ignored_points = 0
        self._version += 1
        if not keep_failures:
            self.clear_failures()

    def clear_failures(self) -> None:
        """Empty the failure map (a new pile)."""
        self._failure.fill(0.0)
        self._version += 1

    @property
    def shape(self) -> tuple[int, int]:
        """(J, K)."""
        return self.spec.shape

    @property
    def quality_counts(self) -> np.ndarray:
        """(J, K, N_q): the quality histogram q of each cell, prior included (a new array)."""
        return self._q_obs + self.spec.prior_count * self.spec.angle_bins

    @property
    def joint_counts(self) -> np.ndarray:
        """(J, K, N_phi, N_q): the joint histogram m of each cell, prior included (a new array)."""
        return self._j_obs + self.spec.prior_count

    @property
    def observation_count(self) -> np.ndarray:
        """(J, K) int: observations received since ``reset``, prior excluded."""
        return self._moments()[0].copy()

    @property
    def failure_map(self) -> np.ndarray:
        """(J, K): the penalty ``best_grasp`` subtracts from the mean quality (read-only)."""
        return _readonly(self._failure)

    # ----------------------------------------------------------------- update
    def add_observation(
        self,
        points_xyz: np.ndarray,
        quality: np.ndarray,
        angle_rad: np.ndarray,
        width_m: np.ndarray,
    ) -> int:
        """Add one detection's world points to the map (Morrison et al. 2019, Sec. IV-A).

        ``points_xyz`` (N, 3) world metres; ``quality`` (N,) in [0, 1] (clipped to its first or
        last bin); ``angle_rad`` (N,) about world z (wrapped mod pi); ``width_m`` (N,). Points
        with any non-finite value or outside the grid are ignored. Returns how many were
        ignored in this call; ``ignored_points`` is the total since ``reset``. Vectorised: ufuncs
        into reused buffers, then ``np.add.at``; no loop over points and no ``np.unique``.
        """
        pts = _as_float(points_xyz)
        if pts.ndim < 1 or pts.shape[-1] != 3:
            raise ValueError(f"add_observation: points_xyz must be (N, 3), got shape {pts.shape}")
        pts = pts.reshape(-1, 3)
        size = pts.shape[0]
        q, a, w = (_as_float(v).reshape(-1) for v in (quality, angle_rad, width_m))
        for name, arr in (("quality", q), ("angle_rad", a), ("width_m", w)):
            if arr.size != size:
                raise ValueError(
                    f"add_observation: {name} must have one value per point ({size}), got {arr.size}"
                )
        if size == 0:
            return 0
        spec = self.spec
        n, nq, na = spec.cells, spec.quality_bins, spec.angle_bins
        inv = 1.0 / spec.cell_size_m
        x0, y0 = spec.origin_xy
        ws = self._work
        # Binning runs in the maps' own precision (float32 maps stay float32); the sums and the
        # points are float64. Mixed-precision ufuncs and add.at would take numpy's slow paths.
        ft = np.result_type(q.dtype, a.dtype)
        if q.dtype != ft:
            q = _cast_into(ws.take("q", size, ft), q)
        if a.dtype != ft:
            a = _cast_into(ws.take("a", size, ft), a)
        if w.dtype != np.float64:
            w = _cast_into(ws.take("w", size, np.float64), w)
        if pts.dtype != np.float64:
            pts = _cast_into(ws.take("pts", 3 * size, np.float64).reshape(size, 3), pts)
        xyz = ws.take("xyz", 3 * size, np.float64).reshape(3, size)
        f = ws.take("f", size, ft)
        g = ws.take("g", size, ft)
        fz = ws.take("fz", size, np.float64)
        cell = ws.take("cell", size, self._index_dtype)
        index = ws.take("index", size, self._index_dtype)
        qb = ws.take("qb", size, self._index_dtype)
        ab = ws.take("ab", size, self._index_dtype)
        valid = ws.take("valid", size, np.bool_)
        tmp = ws.take("tmp", size, np.bool_)
        # Quick range checks on the detector's maps: NaN fails them (min and max propagate it),
        # so in-range maps are also finite and need no per-point check or clipping.
        q_in_range = bool(q.min() >= 0.0 and q.max() <= 1.0)
        a_in_range = bool(a.min() >= 0.0 and a.max() < np.pi)
        w_finite = bool(np.isfinite(w.min()) and np.isfinite(w.max()))
        # One strided read of the points, scaled to cell units on the way: contiguous rows
        # x / cell, y / cell, z from here on.
        np.multiply(pts.T, self._xyz_scale, out=xyz)
        x, y, z = xyz
        with np.errstate(invalid="ignore", over="ignore"):
            # Cell indices shifted by +1 before truncation, so that anything left of the grid
            # truncates to <= 0 and ends at <= -1, failing one unsigned comparison with n. NaN,
            # infinite and huge values convert to the most negative integer (x86) or saturate
            # (ARM), and fail it too (tests/core/test_grid_map.py checks this platform).
            x -= x0 * inv - 1.0
            np.copyto(cell, x, casting="unsafe")
            cell -= 1
            y -= y0 * inv - 1.0
            np.copyto(index, y, casting="unsafe")
            index -= 1
            np.less(cell.view(self._unsigned_dtype), n, out=valid)
            np.less(index.view(self._unsigned_dtype), n, out=tmp)
            valid &= tmp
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
            cell[bad] = self._trash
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
        ignored = int(bad.size)
        self.ignored_points += ignored
        self._version += 1
        if ignored == size:
            return ignored
        np.multiply(cell, nq, out=index)
        index += qb
        np.add.at(self._q_buf, index, 1.0)
        np.multiply(cell, na, out=index)
        index += ab
        index *= nq
        index += qb
        np.add.at(self._j_buf, index, 1.0)
        np.add.at(self._w_buf, cell, w)
        np.add.at(self._h_buf, cell, z)
        return ignored

    def add_failure(self, xy) -> None:
        """Blacklist the neighbourhood of a failed grasp at world ``xy`` (the authors' code).

        failure <- failure_decay * failure + failure_gain * G, where G is the Gaussian of
        ``failure_sigma_m`` about the centre of the cell holding ``xy``, peak 1, cut off past
        3 sigma along each axis: the authors' ``gaussian_filter`` of a one-hot cell, divided by
        its maximum. Accepts (2,) or (3,).
        """
        p = np.asarray(xy, dtype=np.float64).reshape(-1)
        if p.shape not in ((2,), (3,)) or not np.all(np.isfinite(p)):
            raise ValueError(f"add_failure: xy must be 2 (or 3) finite numbers, got {xy!r}")
        cell = self.spec.cell_size_m
        sigma = self.failure_sigma_m / cell
        radius = int(3.0 * sigma + 0.5)  # scipy.ndimage's truncate=3 kernel radius
        x0, y0 = self.spec.origin_xy
        n = self.spec.cells
        ij = np.clip(np.floor((p[:2] - (x0, y0)) / cell), 0, n - 1).astype(int)
        d = np.arange(n)
        gx, gy = (np.where(np.abs(d - c) <= radius, np.exp(-0.5 * ((d - c) / sigma) ** 2), 0.0) for c in ij)
        self._failure *= self.failure_decay
        self._failure += self.failure_gain * np.outer(gx, gy)
        self._version += 1

    # ------------------------------------------------------------- statistics
    def _cached(self, key: str, compute):
        hit = self._cache.get(key)
        if hit is not None and hit[0] == self._version:
            return hit[1]
        value = compute()
        self._cache[key] = (self._version, value)
        return value

    def _moments(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(observation count (J, K) int, mean quality (J, K), total of q with the prior (J, K)),
        cached until the next change."""

        def compute():
            spec = self.spec
            prior = spec.prior_count * spec.angle_bins
            m = self._q_obs @ self._count_basis  # (J, K, 2): count, sum of bin values
            count = np.rint(m[..., 0]).astype(np.int64)
            total = m[..., 0] + prior * spec.quality_bins
            numerator = m[..., 1] + prior * self._qvalues.sum()
            mean = numerator / np.where(total > 0, total, 1.0)
            mean[count == 0] = 0.0
            return count, mean, total

        return self._cached("moments", compute)

    def _entropy_map(self) -> np.ndarray:
        """``quality_entropy(self.quality_counts)`` without its generic checks."""
        prior = self.spec.prior_count * self.spec.angle_bins
        if prior <= 0:
            return quality_entropy(self._q_obs)
        total = self._moments()[2]
        clogc = self._q_obs + prior
        logc = np.log(clogc)
        clogc *= logc
        h = np.log(total)
        h -= (clogc @ self._count_basis[:, 0]) / total
        return np.maximum(h, 0.0, out=h)

    def mean_quality(self) -> np.ndarray:
        """(J, K): count-weighted mean of the quality-bin values over q, prior included as in
        the authors' code (a cell's mean leans toward the prior's 0.5 until it has many
        observations); 0 where a cell has never been observed."""
        return self._moments()[1].copy()

    def mean_angle(self) -> np.ndarray:
        """(J, K) in [0, pi): quality-weighted axial mean of the angle bins (doubled angles),
        over the observations only; 0 where never observed."""
        weights = self._j_obs @ self._qvalues  # (J, K, N_phi)
        s = weights @ np.sin(2.0 * self._avalues)
        c = weights @ np.cos(2.0 * self._avalues)
        return halve_direction(s, c)

    def mean_width(self) -> np.ndarray:
        """(J, K): mean grasp width of the observations, metres; NaN where never observed."""
        return self._mean_of(self._width_sum)

    def mean_height(self) -> np.ndarray:
        """(J, K): mean world z of the observed points (the surface), metres; NaN where never
        observed."""
        return self._mean_of(self._height_sum)

    def entropy(self) -> np.ndarray:
        """(J, K): entropy of each cell's quality histogram q, prior included, nats
        (Morrison et al. 2019, Eq. 2)."""
        return self._cached("entropy", self._entropy_map).copy()

    def selection_score(self) -> np.ndarray:
        """(J, K): the score ``best_grasp`` ranks cells by, -inf where a cell may not be picked.

        The mean quality (of the observations alone with ``selection="observed"``, prior
        included with ``"prior"``) minus the failure map, clipped to [0, 1] (the authors'
        code); -inf on the ``edge_cells`` border,
        where no observation landed and (``"observed"``) where fewer than ``min_observations``
        did or the mean width is under ``min_width_m``.
        """
        return self._cached("score", self._selection_score).copy()

    def _selection_score(self) -> np.ndarray:
        count, mean, _ = self._moments()
        e, n = self.edge_cells, self.spec.cells
        if self.selection == "prior":
            quality, allowed = mean, count > 0
        else:
            sums = self._q_obs @ self._qvalues
            quality = sums / np.maximum(count, 1)
            width = self._width_sum.reshape(count.shape) / np.maximum(count, 1)
            allowed = (count >= self.min_observations) & (width >= self.min_width_m)
        allowed[:e, :] = allowed[n - e:, :] = allowed[:, :e] = allowed[:, n - e:] = False
        return np.where(allowed, np.clip(quality - self._failure, 0.0, 1.0), -np.inf)

    def best_grasp(self) -> Grasp | None:
        """The grasp of the pickable cell with the highest ``selection_score``; None if no cell
        may be picked.

        Its centre is the cell's centre at the cell's mean surface height; angle, width, quality
        and entropy are the cell's (quality: the ranking's score, after the failure penalty).
        """
        return self._cached("best", lambda: next(iter(self.grasp_candidates(1)), None))

    def grasp_candidates(self, limit: int) -> Iterator[Grasp]:
        """Up to ``limit`` grasps of the pickable cells, best ``selection_score`` first, each made
        only when the iteration reaches it (a caller that stops at the first usable one pays for
        no more)."""
        limit = check_int("GridMap.grasp_candidates: limit", limit, 1)
        score = self._cached("score", self._selection_score).reshape(-1)
        pickable = int(np.count_nonzero(np.isfinite(score)))
        if pickable == 0:
            return iter(())
        if limit == 1:  # ties go to the first cell in raster order, as np.argmax breaks them
            top = [int(np.argmax(score))]
        else:
            top = np.argsort(-score, kind="stable")[: min(limit, pickable)]
        return (self._cell_grasp(int(flat)) for flat in top)

    def _cell_grasp(self, k: int) -> Grasp:
        count, mean, _ = self._moments()
        n = self.spec.cells
        i, j = divmod(k, n)
        c = count[i, j]
        weights = self._j_obs[i, j] @ self._qvalues
        qcounts = self._q_obs[i, j] + self.spec.prior_count * self.spec.angle_bins
        quality = mean[i, j] if self.selection == "prior" else float(self._q_obs[i, j] @ self._qvalues / c)
        quality = min(1.0, max(0.0, quality - self._failure[i, j]))
        cached = self._cache.get("entropy")
        entropy = cached[1][i, j] if cached and cached[0] == self._version else quality_entropy(qcounts)
        return Grasp(
            center_xyz=np.array([self._xs[i], self._ys[j], self._height_sum[k] / c]),
            angle_rad=float(axial_mean_rad(self._avalues, weights)),
            width_m=max(0.0, float(self._width_sum[k] / c)),
            quality=float(quality),
            entropy=float(entropy),
        )

    def _mean_of(self, sums: np.ndarray) -> np.ndarray:
        count = self._moments()[0]
        out = np.full(count.shape, np.nan)
        seen = count > 0
        out[seen] = sums.reshape(count.shape)[seen] / count[seen]
        return out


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


def _as_float(values) -> np.ndarray:
    a = np.asarray(values)
    return a if a.dtype.kind == "f" else a.astype(np.float64)


def _readonly(a: np.ndarray) -> np.ndarray:
    v = a.view()
    v.flags.writeable = False
    return v
