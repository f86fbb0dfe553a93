"""The detector's own grasps from its latest frame, best pixel first: the paper's single-viewpoint
baseline, which grasps at GG-CNN's best pixel with no grid map and no failure map (Morrison et
al. 2019, Sec. V-B; the authors' ``ggcnn_service.py``: ``argmax`` of the quality image,
deprojected). A drop-in for ``GridMap`` in the pick loop (``map=single_frame``).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from mvp_tasks.interfaces import Grasp
from mvp_tasks.mapping.grid_map import GridMap, GridSpec
from mvp_tasks.validation import check_int

__all__ = ["SingleFrameGrasps"]


class SingleFrameGrasps:
    """Grasp candidates read straight off the latest frame's pixels, ranked by their quality.

    ``add_observation`` replaces the frame. ``grasp_candidates`` yields the frame's pixels over the
    map's area, highest quality first (ties in the frame's order, as ``np.argmax`` breaks them):
    centre at the pixel's observed surface point, the pixel's angle, width and quality. A failed
    grasp changes nothing (the baseline has no failure map). A ``GridMap`` of ``spec`` holds the
    same frame, for the observed surface the hand's clearance is checked against and for any
    policy that reads a map; ``edge_cells`` rings of it are left out of the candidates.
    """

    def __init__(self, spec: GridSpec | None = None, edge_cells: int = 1) -> None:
        self._map = GridMap(spec, edge_cells=edge_cells, selection="prior")
        self.spec = self._map.spec
        self.edge_cells = self._map.edge_cells
        self._frame: tuple[np.ndarray, ...] | None = None

    def reset(self, keep_failures: bool = True) -> None:
        """Forget the frame (``keep_failures`` is accepted for the loop's sake: there are none)."""
        self._map.reset(keep_failures=False)
        self._frame = None

    def add_observation(self, points_xyz, quality, angle_rad, width_m) -> int:
        """Make this frame the one grasps are read from; returns the points outside the map."""
        self._map.reset(keep_failures=False)
        ignored = self._map.add_observation(points_xyz, quality, angle_rad, width_m)
        p = np.asarray(points_xyz, dtype=np.float64).reshape(-1, 3)
        q = np.asarray(quality, dtype=np.float64).reshape(-1)
        a = np.asarray(angle_rad, dtype=np.float64).reshape(-1)
        w = np.asarray(width_m, dtype=np.float64).reshape(-1)
        n, e = self.spec.cells, self.edge_cells
        inside = np.all(np.isfinite(p), axis=1) & np.isfinite(q) & np.isfinite(a) & np.isfinite(w)
        ij = self.spec.cell_of(np.where(inside[:, None], p[:, :2], self.spec.center_xy))
        inside &= np.all((ij >= e) & (ij < n - e), axis=1)
        self._frame = (p[inside], q[inside], a[inside], w[inside])
        return ignored

    def add_failure(self, xy) -> None:
        """Nothing: the single-view baseline keeps no failure map."""

    def grasp_candidates(self, limit: int) -> Iterator[Grasp]:
        """Up to ``limit`` of the frame's pixel grasps, best quality first, made lazily."""
        limit = check_int("SingleFrameGrasps.grasp_candidates: limit", limit, 1)
        if self._frame is None or self._frame[1].size == 0:
            return iter(())
        p, q, a, w = self._frame
        order = [int(np.argmax(q))] if limit == 1 else np.argsort(-q, kind="stable")[:limit]
        return (Grasp(center_xyz=p[k], angle_rad=float(np.mod(a[k], np.pi)), width_m=max(0.0, float(w[k])),
                      quality=float(np.clip(q[k], 0.0, 1.0))) for k in order)

    def best_grasp(self) -> Grasp | None:
        """The frame's best pixel grasp, None before a frame."""
        return next(self.grasp_candidates(1), None)

    @property
    def observation_count(self) -> np.ndarray:
        """(J, K): the frame's pixels per cell."""
        return self._map.observation_count

    def mean_height(self) -> np.ndarray:
        """(J, K): the frame's mean surface height per cell, NaN where it saw none."""
        return self._map.mean_height()

    def entropy(self) -> np.ndarray:
        """(J, K): the quality entropy of a grid map holding the frame alone."""
        return self._map.entropy()
