"""The grid map's geometry and its per-cell statistics (Morrison et al. 2019, Sec. IV-A, Eq. 2):
``GridSpec`` (cells over the bin and the histogram bins), the quality entropy and the axial mean
of grasp angles. numpy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mvp_tasks.validation import check_int, check_nonnegative, check_positive

__all__ = ["GridSpec", "axial_mean_rad", "halve_direction", "quality_entropy"]


@dataclass(frozen=True)
class GridSpec:
    """Geometry and histogram layout of a grid map (Morrison et al. 2019, Table I).

    ``center_xy``: the grid's centre in the world, metres; ``size_m``: side of the square grid;
    ``cell_size_m``: side of one cell, must divide ``size_m``; ``quality_bins`` (N_q) and
    ``angle_bins`` (N_phi): histogram bins over quality [0, 1] and angle [0, pi);
    ``prior_count``: the count every joint bin starts at (>= 0; the authors' code uses 1).
    """

    center_xy: tuple[float, float] = (0.0, 0.0)
    size_m: float = 0.34
    cell_size_m: float = 0.005
    quality_bins: int = 10
    angle_bins: int = 18
    prior_count: float = 1.0

    def __post_init__(self) -> None:
        try:
            center = tuple(float(v) for v in self.center_xy)
        except (TypeError, ValueError):
            center = ()
        if len(center) != 2 or not all(math.isfinite(v) for v in center):
            raise ValueError(f"GridSpec.center_xy must be 2 finite numbers, got {self.center_xy!r}")
        object.__setattr__(self, "center_xy", center)
        size = check_positive("GridSpec.size_m", self.size_m)
        cell = check_positive("GridSpec.cell_size_m", self.cell_size_m)
        ratio = size / cell
        if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(
                f"GridSpec.cell_size_m must divide size_m into a whole number of cells, got "
                f"cell_size_m={self.cell_size_m!r} for size_m={self.size_m!r} ({ratio:.6g} cells)"
            )
        object.__setattr__(self, "size_m", size)
        object.__setattr__(self, "cell_size_m", cell)
        object.__setattr__(self, "quality_bins", check_int("GridSpec.quality_bins", self.quality_bins, 1))
        object.__setattr__(self, "angle_bins", check_int("GridSpec.angle_bins", self.angle_bins, 1))
        object.__setattr__(self, "prior_count", check_nonnegative("GridSpec.prior_count", self.prior_count))

    @property
    def cells(self) -> int:
        """Cells along each side (J = K)."""
        return round(self.size_m / self.cell_size_m)

    @property
    def shape(self) -> tuple[int, int]:
        """(J, K)."""
        return (self.cells, self.cells)

    @property
    def origin_xy(self) -> tuple[float, float]:
        """World xy of the grid's lower corner (the corner of cell (0, 0)), metres."""
        half = 0.5 * self.size_m
        return (self.center_xy[0] - half, self.center_xy[1] - half)

    def cell_centers_m(self) -> tuple[np.ndarray, np.ndarray]:
        """World x of the cell centres along axis 0 and world y along axis 1, each (J,)."""
        centers = (np.arange(self.cells) + 0.5) * self.cell_size_m
        return self.origin_xy[0] + centers, self.origin_xy[1] + centers

    def quality_values(self) -> np.ndarray:
        """The value each quality bin stands for: its centre, (N_q,)."""
        return (np.arange(self.quality_bins) + 0.5) / self.quality_bins

    def angle_values_rad(self) -> np.ndarray:
        """The angle each angle bin stands for: its centre in [0, pi), (N_phi,)."""
        return (np.arange(self.angle_bins) + 0.5) * (np.pi / self.angle_bins)


def quality_entropy(counts: np.ndarray) -> np.ndarray:
    """Shannon entropy in nats over the last axis of a histogram (Morrison et al. 2019, Eq. 2).

    H(q) = -sum_i p_i log p_i with p = counts / S, S = sum(counts), and 0 log 0 = 0, computed as
    log S - sum_i c_i log c_i / S. An empty histogram (all counts 0, only possible with
    ``prior_count=0``) knows nothing: it gets log(N_q), the maximum.
    """
    c = np.asarray(counts, dtype=np.float64)
    ones = np.ones(c.shape[-1])
    total = c @ ones
    if np.all(c > 0):
        clogc = (c * np.log(c)) @ ones
    else:
        logc = np.zeros_like(c)
        np.log(c, out=logc, where=c > 0)
        clogc = (c * logc) @ ones
    with np.errstate(invalid="ignore", divide="ignore"):
        h = np.log(total) - clogc / total
    return np.where(total > 0, np.maximum(h, 0.0), math.log(c.shape[-1]))


def axial_mean_rad(angle_rad: np.ndarray, weights: np.ndarray, axis: int = -1) -> np.ndarray:
    """Weighted mean of axial angles (defined mod pi), in [0, pi).

    Doubles the angles, averages the unit vectors (cos 2phi, sin 2phi) with the weights and
    halves the result's direction, as the authors' code does (the paper's printed formula
    averages phi itself, which would put 5 deg and 175 deg at 90 deg). Where the weighted vector
    is zero the result is 0.
    """
    angle_rad = np.asarray(angle_rad, dtype=np.float64)
    weights = np.asarray(weights, dtype=np.float64)
    s = (weights * np.sin(2.0 * angle_rad)).sum(axis=axis)
    c = (weights * np.cos(2.0 * angle_rad)).sum(axis=axis)
    return halve_direction(s, c)


def halve_direction(s: np.ndarray, c: np.ndarray) -> np.ndarray:
    s = np.asarray(s, dtype=np.float64)
    c = np.asarray(c, dtype=np.float64)
    scale = np.maximum(np.abs(s), np.abs(c))
    zero = scale <= 1e-12 * np.maximum(1.0, scale.max(initial=0.0))
    a = np.mod(0.5 * np.arctan2(s, c), np.pi)
    a = np.where(zero | (a >= np.pi), 0.0, a)
    return a
