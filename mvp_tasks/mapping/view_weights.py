"""Grid-map statistics with every view counted once per cell (``GridMap(view_weighting="per_view")``).

The authors' map counts points: a view from 0.2 m puts about six times as many pixels into a
5 mm cell as one from 0.5 m, so the lowest views dominate a cell's mean quality, angle and
width. Here a point of a view that put ``k`` points into its cell weighs ``1 / k``: each view
adds one unit of weight to each cell it saw, and a cell's statistics are the means over its
views. The histograms (and so the entropy that the policies read) are the authors' either way.
"""

from __future__ import annotations

import numpy as np

from mvp_tasks.datatypes import GridSpec
from mvp_tasks.mapping.binning import BinnedPoints


class PerViewSums:
    """Per-view-weighted sums of a grid's observations: views, quality, quality per angle bin,
    width and height of each cell (flat, with the binner's trash cell at the end)."""

    def __init__(self, spec: GridSpec) -> None:
        n, na = spec.cells, spec.angle_bins
        self.cells, self.angle_bins = n * n, na
        self._qvalues = spec.quality_values()
        self._views = np.zeros(n * n + 1)
        self._quality = np.zeros(n * n + 1)
        self._angle = np.zeros((n * n + 1) * na)
        self._width = np.zeros(n * n + 1)
        self._height = np.zeros(n * n + 1)

    def reset(self) -> None:
        for a in (self._views, self._quality, self._angle, self._width, self._height):
            a.fill(0.0)

    def add(self, binned: BinnedPoints) -> None:
        """Add one view's binned points, each weighing 1 / (the view's points in its cell)."""
        cell = binned.cell
        per_cell = np.bincount(cell, minlength=self.cells + 1).astype(np.float64)
        weight = 1.0 / per_cell[cell]
        quality = weight * self._qvalues[binned.quality_bin]
        self._views += per_cell > 0
        np.add.at(self._quality, cell, quality)
        np.add.at(self._angle, cell.astype(np.intp) * self.angle_bins + binned.angle_bin, quality)
        np.add.at(self._width, cell, weight * binned.width_m)
        np.add.at(self._height, cell, weight * binned.height_m)

    def views(self) -> np.ndarray:
        """(cells,): how many views put points into each cell."""
        return self._views[: self.cells]

    def mean(self, name: str) -> np.ndarray:
        """(cells,): the per-view mean of ``"quality"``, ``"width"`` or ``"height"`` (0 where
        no view saw the cell)."""
        sums = {"quality": self._quality, "width": self._width, "height": self._height}[name][: self.cells]
        return sums / np.maximum(self.views(), 1.0)

    def cell_means(self, k: int) -> tuple[float, float, float]:
        """Cell ``k``'s per-view mean quality, width and height (one cell of :meth:`mean`)."""
        views = max(float(self._views[k]), 1.0)
        return float(self._quality[k]) / views, float(self._width[k]) / views, float(self._height[k]) / views

    def angle_weights(self, k: int) -> np.ndarray:
        """(N_phi,): cell ``k``'s per-view-weighted quality in each angle bin."""
        return self._angle[k * self.angle_bins:(k + 1) * self.angle_bins]
