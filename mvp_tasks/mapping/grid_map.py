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

import numpy as np

from mvp_tasks.mapping.binning import PointBinner
from mvp_tasks.mapping.grid_maths import GridSpec, axial_mean_rad, halve_direction, quality_entropy
from mvp_tasks.mapping.selection import GraspSelection
from mvp_tasks.mapping.view_weights import PerViewSums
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
    "ANGLE_RULES",
    "OUTSIDE_POINTS",
    "SELECTIONS",
    "VIEW_WEIGHTINGS",
    "GridMap",
    "GridSpec",
    "axial_mean_rad",
    "quality_entropy",
]


#: What ``GridMap.add_observation`` does with a point outside the map (see ``GridMap``).
OUTSIDE_POINTS = ("drop", "clip")
#: How a cell's grasp angle comes from its joint histogram (see ``GridMap``).
ANGLE_RULES = ("axial_mean", "mode")
#: How much a point weighs in the statistics a cell is picked by (see ``GridMap``).
VIEW_WEIGHTINGS = ("pixels", "per_view")


class GridMap(GraspSelection):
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

    ``outside_points``: what ``add_observation`` does with a finite point outside the map:
    "drop" ignores it; "clip" adds it to the nearest border cell, as the authors' code does
    (``GridWorld.pos_to_cell`` clips the cell indices), so the outer ring collects what the camera
    sees past the map's edge.

    ``angle_rule``: a picked cell's grasp angle is the quality-weighted axial mean of its angle
    bins (``"axial_mean"``, the authors' code) or the centre of the angle bin holding the most
    quality-weighted observations (``"mode"``: views that disagree do not average into an angle
    none of them saw).

    ``view_weighting``: every point weighs the same in the picked cell's quality, angle, width
    and height (``"pixels"``, the authors' code), or a view's points in a cell share one unit of
    weight (``"per_view"``, :mod:`~mvp_tasks.mapping.view_weights`: a view from low down, with
    many pixels in each cell, counts no more than one from high up). Needs
    ``selection="observed"``; the histograms, the entropy and ``min_observations`` count points
    either way.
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
        outside_points: str = "clip",
        angle_rule: str = "axial_mean",
        view_weighting: str = "pixels",
    ) -> None:
        spec = GridSpec() if spec is None else spec
        if not isinstance(spec, GridSpec):
            raise TypeError(f"GridMap.spec must be a GridSpec, got {type(spec).__name__}")
        self.spec = spec
        n = spec.cells
        self.edge_cells = check_int("map.edge_cells", edge_cells, 0)
        if 2 * self.edge_cells >= n:
            raise ValueError(
                f"map.edge_cells must leave cells to pick from: need 2 * edge_cells < {n}, "
                f"got edge_cells={edge_cells!r}"
            )
        self.failure_sigma_m = check_positive("map.failure_sigma_m", failure_sigma_m)
        self.failure_decay = check_fraction("map.failure_decay", failure_decay, low_open=False)
        self.failure_gain = check_nonnegative("map.failure_gain", failure_gain)
        self.selection = check_choice("map.selection", selection, SELECTIONS)
        self.min_observations = check_int("map.min_observations", min_observations, 1)
        self.min_width_m = check_nonnegative("map.min_width_m", min_width_m)
        self.angle_rule = check_choice("map.angle_rule", angle_rule, ANGLE_RULES)
        self.view_weighting = check_choice("map.view_weighting", view_weighting, VIEW_WEIGHTINGS)
        if self.view_weighting == "per_view" and self.selection != "observed":
            raise ValueError(f"map.view_weighting='per_view' needs map.selection='observed', "
                             f"got selection={selection!r}")
        self._per_view = PerViewSums(spec) if self.view_weighting == "per_view" else None

        nq, na = spec.quality_bins, spec.angle_bins
        # Observed counts only (the prior is added when read). One extra "trash" cell at flat
        # index n * n takes the ignored points (see .binning).
        self.outside_points = check_choice("map.outside_points", outside_points, OUTSIDE_POINTS)
        self._binner = PointBinner(spec, clip_outside=self.outside_points == "clip")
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
        self._version = 0
        self._cache: dict[str, tuple[int, object]] = {}
        self.ignored_points = 0

    # ------------------------------------------------------------------ state
    def reset(self, keep_failures: bool = True) -> None:
        """Forget every observation (a new attempt). The failure map persists unless
        ``keep_failures`` is False (a new pile)."""
        for a in (self._q_buf, self._j_buf, self._w_buf, self._h_buf):
            a.fill(0.0)
        if self._per_view is not None:
            self._per_view.reset()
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
        binned = self._binner.bin(pts, q, a, w)
        cell, qb, ab, index = binned.cell, binned.quality_bin, binned.angle_bin, binned.scratch
        nq, na = self.spec.quality_bins, self.spec.angle_bins
        ignored = binned.ignored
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
        np.add.at(self._w_buf, cell, binned.width_m)
        np.add.at(self._h_buf, cell, binned.height_m)
        if self._per_view is not None:
            self._per_view.add(binned)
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
        sigma = self.failure_sigma_m / self.spec.cell_size_m
        radius = int(3.0 * sigma + 0.5)  # scipy.ndimage's truncate=3 kernel radius
        n = self.spec.cells
        ij = np.clip(self.spec.cell_of(p), 0, n - 1)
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

    def _mean_of(self, sums: np.ndarray) -> np.ndarray:
        count = self._moments()[0]
        out = np.full(count.shape, np.nan)
        seen = count > 0
        out[seen] = sums.reshape(count.shape)[seen] / count[seen]
        return out


def _as_float(values) -> np.ndarray:
    a = np.asarray(values)
    return a if a.dtype.kind == "f" else a.astype(np.float64)


def _readonly(a: np.ndarray) -> np.ndarray:
    v = a.view()
    v.flags.writeable = False
    return v
