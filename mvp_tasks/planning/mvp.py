"""The Multi-View Picking controller (Morrison, Corke, Leitner, ICRA 2019, Sec. IV-B/C).

At every control step the camera moves toward the viewpoint of highest utility

    U(p) = E[I](p) - gamma * r(p)

inside a local window around it. E[I] is the expected information gain of a view from above
each cell: the quality entropy of the grid map weighted by a Gaussian over the camera's
footprint at the current height (sigma = footprint width / 6). r(p) is the exploration cost:
the distance to the cell of best mean quality, in units of ``distance_scale_m``, scaled by
how far the camera has descended: 0 at the start, 1 from ``cost_ramp_m`` below it (the
authors' code). numpy and scipy.ndimage.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from scipy.ndimage import gaussian_filter

from mvp_tasks.planning.base import (
    ObservesEveryStep,
    as_xyz,
    check_fraction,
    check_heights,
    check_positive,
    descending_velocity,
)
from mvp_tasks.validation import check_choice, check_in_range, check_nonnegative

__all__ = [
    "DEFAULT_FOV_RAD",
    "INFORMATION_BORDERS",
    "MVPPolicy",
    "expected_information_gain",
    "cost_height_factor",
    "exploration_cost",
    "footprint_kernel",
    "footprint_width_m",
    "reflected_information_gain",
]

#: Horizontal field of view of a 640 x 480 D435-like depth camera with a 58 deg vertical FOV:
#: 2 atan(tan(29 deg) * 640 / 480) ~ 1.273 rad.
DEFAULT_FOV_RAD = 2.0 * math.atan(math.tan(math.radians(29.0)) * 640.0 / 480.0)

#: How E[I] treats the map's border: "reflect" blurs the whole entropy map with a reflecting
#: border (the authors' code); "inside" averages only the map cells inside the footprint,
#: leaving out the ``edge_cells`` rings where no grasp is picked.
INFORMATION_BORDERS = ("reflect", "inside")


def footprint_width_m(height_m: float, fov_rad: float) -> float:
    """Width of the ground the camera sees from ``height_m`` straight down: 2 z tan(fov / 2)."""
    return 2.0 * max(0.0, float(height_m)) * math.tan(0.5 * fov_rad)


def footprint_kernel(
    n: int, cell_size_m: float, sigma_m: float, half_width_m: float, rows: np.ndarray | None = None
) -> np.ndarray:
    """(n, n) matrix A with A[i, i'] = exp(-((i - i') cell)^2 / (2 sigma^2)) where
    |i - i'| cell <= half_width_m (inside the square footprint), else 0; only the ``rows``
    (indices) of it if given."""
    radius = math.floor(half_width_m / cell_size_m + 1e-9)
    rows = np.arange(n) if rows is None else np.asarray(rows)
    d = np.abs(rows[:, None] - np.arange(n)[None, :])
    return np.where(d <= radius, np.exp(-0.5 * (d * (cell_size_m / sigma_m)) ** 2), 0.0)


def expected_information_gain(
    entropy: np.ndarray,
    cell_size_m: float,
    sigma_m: float,
    half_width_m: float,
    rows: np.ndarray | None = None,
    cols: np.ndarray | None = None,
    border_cells: int = 0,
) -> np.ndarray:
    """E[I] of a view centred over each cell (Morrison et al. 2019, Sec. IV-B, Eq. 3).

    The Gaussian-weighted mean of the entropy map (J, K) over the map cells inside the square
    footprint of half-side ``half_width_m``: sum_c' w(c, c') H(c') / sum_c' w(c, c'), with
    w = exp(-|x_c - x_c'|^2 / (2 sigma^2)). The part of a footprint that falls off the map is
    left out rather than counted as zero entropy, so the map's border does not pull every view
    to its centre (the authors blur the entropy map with a reflecting border); so are the
    outer ``border_cells`` rings of the map, where no grasp is ever chosen (a view over them
    only has them: 0). Separable: (A_J (m H) A_K^T) / ((A_J m_J)(A_K m_K)^T) with the
    matrices of ``footprint_kernel`` and m the inner-cell mask. With ``rows`` / ``cols``
    (index arrays) only the views above those cells, (len(rows), len(cols)).
    """
    h = np.asarray(entropy, dtype=np.float64)
    if h.ndim != 2:
        raise ValueError(f"expected_information_gain: entropy must be (J, K), got shape {h.shape}")
    check_positive("expected_information_gain.sigma_m", sigma_m)
    if isinstance(border_cells, bool) or not isinstance(border_cells, numbers.Integral) or not (
        0 <= border_cells and 2 * border_cells < min(h.shape)
    ):
        raise ValueError(f"expected_information_gain: border_cells must be an integer in "
                         f"[0, {(min(h.shape) - 1) // 2}] for a {h.shape} map, got {border_cells!r}")
    a_j = footprint_kernel(h.shape[0], cell_size_m, sigma_m, half_width_m, rows)
    a_k = footprint_kernel(h.shape[1], cell_size_m, sigma_m, half_width_m, cols)
    b = int(border_cells)
    m_j, m_k = np.zeros(h.shape[0]), np.zeros(h.shape[1])
    m_j[b:h.shape[0] - b], m_k[b:h.shape[1] - b] = 1.0, 1.0
    weight = np.outer(a_j @ m_j, a_k @ m_k)
    gain = a_j @ (h * np.outer(m_j, m_k)) @ a_k.T
    return np.divide(gain, weight, out=np.zeros_like(gain), where=weight > 0)


def reflected_information_gain(entropy: np.ndarray, cell_size_m: float, footprint_width_m: float) -> np.ndarray:
    """E[I] as the authors' code computes it: the entropy map (J, K) blurred by a Gaussian of
    sigma = (footprint width in whole cells) / 6, cut at 3 sigma, with a reflecting border
    (``scipy.ndimage.gaussian_filter``; Morrison et al. 2019, Eq. 3). A footprint under one
    cell gives the entropy itself."""
    h = np.asarray(entropy, dtype=np.float64)
    sigma_cells = math.floor(footprint_width_m / cell_size_m + 1e-9) / 6.0
    if sigma_cells <= 0.0:
        return h.copy()
    return gaussian_filter(h, sigma_cells, mode="reflect", truncate=3.0)


def cost_height_factor(camera_z_m: float, z_start_m: float, ramp_m: float) -> float:
    """The exploration cost's height factor (the authors' code): 1 - clip((z - z_full) / ramp_m
    + 0.01, 0, 1) with z_full = z_start_m - ramp_m, so ~0 at the start height and 1 from
    ``ramp_m`` below it down."""
    z_full = z_start_m - ramp_m
    return 1.0 - min(1.0, max(0.0, (camera_z_m - z_full) / ramp_m + 0.01))


def exploration_cost(
    xs_m: np.ndarray,
    ys_m: np.ndarray,
    best_xy: np.ndarray | None,
    height_factor: float,
    distance_scale_m: float,
) -> np.ndarray:
    """r(p) for a viewpoint above each cell (Morrison et al. 2019, Sec. IV-C, Eq. 4).

    ||p_xy - c_xy|| / distance_scale_m * ``height_factor`` (``cost_height_factor``); ``xs_m``
    (J,), ``ys_m`` (K,) the cell centres, ``best_xy`` the best cell c (None: no grasp yet, cost 0).
    """
    xs = np.asarray(xs_m, dtype=np.float64)
    ys = np.asarray(ys_m, dtype=np.float64)
    if best_xy is None:
        return np.zeros((xs.size, ys.size))
    dist = np.hypot(xs[:, None] - best_xy[0], ys[None, :] - best_xy[1])
    return dist * (height_factor / distance_scale_m)


class MVPPolicy(ObservesEveryStep):
    """Multi-View Picking: next-best-view reaching (Morrison et al. 2019, Sec. IV).

    ``gamma`` >= 0: exploration cost weight (the paper sweeps 0.0 ... 0.7); ``z_max_m`` /
    ``z_min_m``: start and final camera heights above the bin floor; ``fov_rad``: the field of
    view whose footprint weights the entropy; ``window_m``: radius of the local window the
    target is chosen in (the horizontal part is offset / window_m, so at most 1);
    ``distance_scale_m``: unit of the cost's distance; ``cost_ramp_m``: the cost's height factor
    grows from 0 at ``z_max_m`` to 1 at ``cost_ramp_m`` below it (the authors' 0.55 -> 0.40 m);
    ``min_descent_share``: the smallest
    |v_z| (the horizontal part is capped at sqrt(1 - share^2)) so that every reach ends within
    (z_max - z_min) / (share * speed) seconds; ``control_period_s`` / ``speed_mps``: the loop's
    rate and speed, which set the stop tolerance (half a step above ``z_min_m``);
    ``information_border``: one of ``INFORMATION_BORDERS``, "reflect" (the authors' blur) or
    "inside" (only the map's pickable cells count).
    """

    def __init__(
        self,
        gamma: float,
        z_max_m: float = 0.5,
        z_min_m: float = 0.2,
        fov_rad: float = DEFAULT_FOV_RAD,
        window_m: float = 0.1,
        distance_scale_m: float = 0.15,
        cost_ramp_m: float = 0.15,
        min_descent_share: float = 0.3,
        control_period_s: float = 0.1,
        speed_mps: float = 0.1,
        information_border: str = "reflect",
    ) -> None:
        self.gamma = check_nonnegative("controller.gamma", gamma)
        self.z_max_m, self.z_min_m = check_heights("controller", z_max_m, z_min_m)
        self.fov_rad = check_in_range("controller.fov_rad", fov_rad, 0.0, math.pi, "rad", low_open=True,
                                      high_open=True)
        self.window_m = check_positive("controller.window_m", window_m)
        self.distance_scale_m = check_positive("controller.distance_scale_m", distance_scale_m)
        self.cost_ramp_m = check_positive("controller.cost_ramp_m", cost_ramp_m)
        self.min_descent_share = check_fraction("controller.min_descent_share", min_descent_share, low_open=False)
        self.control_period_s = check_positive("controller.control_period_s", control_period_s)
        self.speed_mps = check_positive("controller.speed_mps", speed_mps)
        self.information_border = check_choice("controller.information_border", information_border,
                                               INFORMATION_BORDERS)
        self._max_horizontal = math.sqrt(1.0 - self.min_descent_share**2)
        self._stop_tolerance_m = 0.5 * self.speed_mps * self.control_period_s
        self._viewpoints = 0

    def information_gain(self, grid, camera_z_m: float, rows=None, cols=None) -> np.ndarray:
        """(J, K): E[I] of a view from ``camera_z_m`` above each cell of ``grid`` (only the
        ``rows`` x ``cols`` cells if given)."""
        width = footprint_width_m(camera_z_m, self.fov_rad)
        cell = grid.spec.cell_size_m
        if self.information_border == "reflect":
            gain = reflected_information_gain(grid.entropy(), cell, width)
            gain = gain if rows is None else gain[np.asarray(rows)]
            return gain if cols is None else gain[:, np.asarray(cols)]
        sigma = max(width / 6.0, 1e-3 * cell)
        return expected_information_gain(grid.entropy(), cell, sigma, 0.5 * width, rows, cols, grid.edge_cells)

    def utility(self, grid, camera_xyz: np.ndarray, rows=None, cols=None) -> np.ndarray:
        """(J, K): U = E[I] - gamma * r for a view above each cell at the camera's height (only
        the ``rows`` x ``cols`` cells if given)."""
        p = as_xyz("MVPPolicy.utility: camera_xyz", camera_xyz)
        gain = self.information_gain(grid, p[2], rows, cols)
        if self.gamma == 0.0:
            return gain
        best = grid.best_grasp()
        xs, ys = grid.spec.cell_centers_m()
        cost = exploration_cost(
            xs if rows is None else xs[rows], ys if cols is None else ys[cols],
            None if best is None else best.center_xyz[:2],
            cost_height_factor(p[2], self.z_max_m, self.cost_ramp_m), self.distance_scale_m,
        )
        return gain - self.gamma * cost

    def command(self, grid, camera_xyz: np.ndarray) -> np.ndarray | None:
        """Unit velocity (3,) toward the best utility inside the window, descending; None once
        the camera is within half a step of ``z_min_m``.

        The target is the cell of highest U whose centre lies within ``window_m`` of the
        camera's xy; the horizontal part is (target - camera) / window_m (Sec. IV-C).
        """
        p = as_xyz("MVPPolicy.command: camera_xyz", camera_xyz)
        if p[2] <= self.z_min_m + self._stop_tolerance_m:
            return None
        xs, ys = grid.spec.cell_centers_m()
        rows = np.flatnonzero(np.abs(xs - p[0]) <= self.window_m)
        cols = np.flatnonzero(np.abs(ys - p[1]) <= self.window_m)
        dx = xs[rows, None] - p[0]
        dy = ys[None, cols] - p[1]
        inside = dx * dx + dy * dy <= self.window_m * self.window_m
        if not inside.any():
            # Off the map: head back toward its centre.
            offset = np.array(grid.spec.center_xy) - p[:2]
            horizontal = offset / np.linalg.norm(offset)
        else:
            u = self.utility(grid, p, rows, cols)
            i, j = np.unravel_index(int(np.argmax(np.where(inside, u, -np.inf))), u.shape)
            horizontal = np.array([dx[i, 0], dy[0, j]]) / self.window_m
        return descending_velocity(horizontal, self._max_horizontal)
