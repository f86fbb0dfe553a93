"""Which cell of the grid map is grasped, and the grasp it gives (Morrison et al. 2019, Sec. IV-A;
the authors' code where the paper is silent)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from mvp_tasks.interfaces import Grasp
from mvp_tasks.mapping.grid_maths import axial_mean_rad, quality_entropy
from mvp_tasks.validation import check_int


class GraspSelection:
    """The ranking and grasps of :class:`~mvp_tasks.mapping.grid_map.GridMap`, a mixin over its
    histograms (``_q_obs``, ``_j_obs``), sums, per-view sums (``_per_view``, None unless
    ``view_weighting="per_view"``), failure map, cache and selection settings."""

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
        elif self._per_view is not None:
            quality, width = (self._per_view.mean(name).reshape(count.shape) for name in ("quality", "width"))
            allowed = (count >= self.min_observations) & (width >= self.min_width_m)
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
        qcounts = self._q_obs[i, j] + self.spec.prior_count * self.spec.angle_bins
        if self._per_view is not None:
            weights = self._per_view.angle_weights(k)
            quality, width, height = self._per_view.cell_means(k)
        else:
            weights = self._j_obs[i, j] @ self._qvalues
            quality = mean[i, j] if self.selection == "prior" else float(self._q_obs[i, j] @ self._qvalues / c)
            width, height = float(self._width_sum[k] / c), float(self._height_sum[k] / c)
        quality = min(1.0, max(0.0, quality - self._failure[i, j]))
        cached = self._cache.get("entropy")
        entropy = cached[1][i, j] if cached and cached[0] == self._version else quality_entropy(qcounts)
        return Grasp(
            center_xyz=np.array([self._xs[i], self._ys[j], height]),
            angle_rad=float(axial_mean_rad(self._avalues, weights) if self.angle_rule == "axial_mean"
                            else self._avalues[int(np.argmax(weights))]),
            width_m=max(0.0, width),
            quality=float(quality),
            entropy=float(entropy),
        )
