"""Where the depth camera returns nothing: the share of the wrist camera's rays, traced to the
floor, that came back invalid, per cell (beyond the paper).

A transparent object (``sensors.materials``) returns no depth for about half its pixels and the
floor behind it for the rest, so the grid map sees the floor through it and never offers a grasp
on it. Traced to the floor plane, its invalid pixels fall on its footprint in every view (and on
its shadow, the footprint stretched away from the camera); elsewhere the D435 model loses 0.2 %
of the rays, and more along depth edges, thin lines one or two cells wide. A blob of cells where
a large share of the rays came back invalid is an object the camera cannot see:
:meth:`MissingDepthMap.blobs` finds them, and the pick loop grasps one when the grid map has no
cell to pick, or none the hand can execute (``experiment.grasp_missing_depth``).

Conventions as ``mapping.grid_map``: arrays indexed ``[ix, iy]``, world metres. numpy and OpenCV only.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from mvp_tasks.datatypes import GridSpec
from mvp_tasks.validation import check_fraction, check_int, check_nonnegative

__all__ = ["MissingDepthMap", "UnseenBlob"]


@dataclass(frozen=True)
class UnseenBlob:
    """One object the camera cannot see, in a blob of cells whose rays mostly came back invalid
    (objects that touch make one blob with a peak of its distance transform each; each of its
    cells belongs to the nearest peak): its centre (its cells' share-weighted mean), ``radius_m``
    from its peak to the nearest cell outside the blob, its cells (``cells_xy``, their centres;
    ``cell_m``, their side), the direction of their narrowest spread about world z in [0, pi)
    (the axis fingers would close along) and their mean share of invalid rays."""

    center_xy: np.ndarray
    radius_m: float
    angle_rad: float
    cells_xy: np.ndarray
    cell_m: float
    missing_share: float

    def extent_m(self, angle_rad: float, half_width_m: float = 0.01) -> float:
        """How far apart fingers closing along ``angle_rad`` about world z through the centre must
        open to clear the cells, the fingers ``2 * half_width_m`` wide: the span along it of the
        cells within ``half_width_m`` of that line (plus a cell)."""
        u = np.array([np.cos(angle_rad), np.sin(angle_rad)])
        d = self.cells_xy - self.center_xy
        along, off = d @ u, d @ np.array([-u[1], u[0]])
        band = along[np.abs(off) <= half_width_m + self.cell_m / 2]
        return float(np.ptp(band)) + self.cell_m if len(band) else self.cell_m


class MissingDepthMap:
    """Per-cell counts of the rays traced to the floor, and of those that came back invalid.

    ``spec``: the grid (the grid map's; it is centred on the bin). ``min_share``: a cell is part of
    a blob when at least this share of its rays came back invalid (the D435 model loses half of a
    transparent surface's, ``sensor.transparent_dropout``), from at least ``min_rays`` rays;
    ``wall_margin_m``: cells whose centre lies within this of the bin's inner walls
    (``inner_half_m`` from its centre) or beyond are never part of one (the walls' depth edges lie
    there); a 3 x 3 opening then removes lines up to two cells wide (depth edges), and a blob needs
    ``min_cells`` cells.
    """

    def __init__(self, spec: GridSpec | None = None, inner_half_m: float = 0.15, min_share: float = 0.25,
                 min_rays: int = 10, min_cells: int = 16, wall_margin_m: float = 0.01) -> None:
        self.spec = GridSpec() if spec is None else spec
        self.inner_half_m = check_nonnegative("missing_depth.inner_half_m", inner_half_m)
        self.min_share = check_fraction("missing_depth.min_share", min_share)
        self.min_rays = check_int("missing_depth.min_rays", min_rays, 1)
        self.min_cells = check_int("missing_depth.min_cells", min_cells, 1)
        self.wall_margin_m = check_nonnegative("missing_depth.wall_margin_m", wall_margin_m)
        self.reset()

    def reset(self) -> None:
        """Forget every ray (the pick loop resets it with the grid map, each reach)."""
        self.rays = np.zeros(self.spec.shape, np.int64)
        self.missing = np.zeros(self.spec.shape, np.int64)

    def add_view(self, floor_xy: np.ndarray, invalid: np.ndarray) -> None:
        """Add one view's rays: where each meets the floor, (N, 2) world xy (NaN: it does not), and
        whether it came back invalid, (N,) bool. Rays meeting the floor outside the map are dropped."""
        floor_xy = np.asarray(floor_xy, dtype=np.float64).reshape(-1, 2)
        invalid = np.asarray(invalid, dtype=bool).reshape(-1)
        if len(invalid) != len(floor_xy):
            raise ValueError(f"MissingDepthMap.add_view: invalid must have one flag per ray ({len(floor_xy)}), "
                             f"got {len(invalid)}")
        n, (x0, y0), cell = self.spec.cells, self.spec.origin_xy, self.spec.cell_size_m
        with np.errstate(invalid="ignore"):  # column by column: a reduction over an axis of 2 is the slow path
            i, j = np.floor((floor_xy[:, 0] - x0) / cell), np.floor((floor_xy[:, 1] - y0) / cell)
            inside = (i >= 0) & (i < n) & (j >= 0) & (j < n)
        flat = (i[inside] * n + j[inside]).astype(np.int64)
        self.rays += np.bincount(flat, minlength=n * n).reshape(n, n)
        self.missing += np.bincount(flat[invalid[inside]], minlength=n * n).reshape(n, n)

    def share(self) -> np.ndarray:
        """(J, K) share of each cell's rays that came back invalid (0 where it has fewer than ``min_rays``)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            share = self.missing / self.rays
        return np.where(self.rays >= self.min_rays, share, 0.0)

    def blobs(self) -> list[UnseenBlob]:
        """The objects the camera cannot see (see the class and ``UnseenBlob``), the widest first."""
        share = self.share()
        n, cell = self.spec.cells, self.spec.cell_size_m
        centres = np.asarray(self.spec.origin_xy) + (np.arange(n) + 0.5)[:, None] * cell
        cx, cy = np.meshgrid(centres[:, 0], centres[:, 1], indexing="ij")
        inner = self.inner_half_m - self.wall_margin_m  # the map is centred on the bin
        mask = ((share >= self.min_share) & (np.abs(cx - self.spec.center_xy[0]) < inner)
                & (np.abs(cy - self.spec.center_xy[1]) < inner)).astype(np.uint8)
        kernel = np.ones((3, 3), np.uint8)
        mask = cv2.dilate(cv2.erode(mask, kernel), kernel) & mask
        count, labels = cv2.connectedComponents(mask, connectivity=8)
        large = np.bincount(labels.ravel(), minlength=count) >= self.min_cells
        large[0] = False
        depth = cv2.distanceTransform(mask, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)  # cells to the nearest one outside
        peaks = _objects(depth, labels, large[labels] & (depth >= cv2.dilate(depth, np.ones((5, 5), np.uint8))))
        found = []
        for label in np.flatnonzero(large):
            ours = [p for p in peaks if labels[p] == label]
            i, j = np.nonzero(labels == label)
            nearest = np.argmin([np.hypot(i - p, j - q) for p, q in ours], axis=0)
            for k, peak in enumerate(ours):
                mine = nearest == k
                found.append(self._blob(peak, depth, np.c_[cx[i[mine], j[mine]], cy[i[mine], j[mine]]],
                                        share[i[mine], j[mine]]))
        return sorted(found, key=lambda b: -b.radius_m)

    def _blob(self, peak: tuple[int, int], depth: np.ndarray, xy: np.ndarray, share: np.ndarray) -> UnseenBlob:
        """The object whose deepest cell is ``peak`` and whose cells are centred at ``xy``: its
        centre is theirs (share-weighted; the peak's where that lies outside the blob), its axes
        from their spread."""
        centre = np.average(xy, axis=0, weights=share)
        if depth[tuple(self.spec.cell_of(centre))] < 1:
            centre = np.asarray(self.spec.origin_xy) + (np.asarray(peak) + 0.5) * self.spec.cell_size_m
        d = xy - centre
        _, vectors = np.linalg.eigh(d.T @ d)  # ascending: the first is the narrowest direction
        narrow = vectors[:, 0]
        return UnseenBlob(center_xy=centre, radius_m=float(depth[peak]) * self.spec.cell_size_m,
                          angle_rad=float(np.mod(np.arctan2(narrow[1], narrow[0]), np.pi)), cells_xy=xy,
                          cell_m=self.spec.cell_size_m, missing_share=float(share.mean()))


def _objects(depth: np.ndarray, labels: np.ndarray, peaks: np.ndarray) -> list[tuple[int, int]]:
    """One peak of the distance transform ``depth`` per object, the deepest first: a peak is
    another object's unless, in the same blob, it lies within the radius of a deeper one kept
    before it or the straight line to that one stays within a cell of the shallower's depth (a
    ridge, as along a box); two objects that touch have a saddle between them."""
    kept: list[tuple[int, int]] = []
    for p in sorted(zip(*np.nonzero(peaks)), key=lambda ij: (-depth[ij], ij)):
        if not any(labels[q] == labels[p] and _same_object(depth, p, q) for q in kept):
            kept.append((int(p[0]), int(p[1])))
    return kept


def _same_object(depth: np.ndarray, p: tuple[int, int], q: tuple[int, int]) -> bool:
    """Whether peak ``p`` belongs to the object of the deeper peak ``q`` (see ``_objects``)."""
    distance = float(np.hypot(p[0] - q[0], p[1] - q[1]))
    if distance < depth[q]:
        return True
    line = np.round(np.linspace(p, q, max(2, int(np.ceil(distance)) + 1))).astype(int)
    return bool(depth[line[:, 0], line[:, 1]].min() >= min(depth[p], depth[q]) - 1.0)
