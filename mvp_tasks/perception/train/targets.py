"""Grasp rectangles: GG-CNN training targets and the rectangle IoU-accuracy metric.

Image conventions (those of GG-CNN and the Cornell grasping dataset): pixel (row, col);
a grasp's ``angle_rad`` phi in [0, pi) is the direction of the finger (closing) axis,
measured from the +col axis towards -row, i.e. counter-clockwise as the image is shown:
the finger axis is (d_row, d_col) = (-sin phi, cos phi) (:func:`finger_axis`).
``width_px`` is the opening along that axis and ``length_px`` the jaw size across it.

Targets (Morrison et al., RSS 2018, Sec. IV-B): each rectangle's centre third along the
width is filled with Q = 1, cos 2phi, sin 2phi and width / 150; elsewhere all are 0.

Metric (ibid. Sec. VI-A, after Jiang et al. 2011): a predicted grasp is correct when for
some labelled rectangle its angle is within 30 degrees and the rectangles' IoU > 0.25.
Predicted rectangles come from the quality peak(s), with jaw size width / 2 as in the
authors' evaluation code.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import cv2
import numpy as np

from mvp_tasks.perception.preprocessing import WIDTH_SCALE_PX

#: Columns of a grasp row: centre row, centre col (px), angle (rad), width, length (px).
GRASP_COLUMNS = ("center_row", "center_col", "angle_rad", "width_px", "length_px")


def finger_axis(angle_rad) -> tuple[np.ndarray, np.ndarray]:
    """(d_row, d_col) of the finger axis of grasps at ``angle_rad``: (-sin phi, cos phi)."""
    a = np.asarray(angle_rad, dtype=np.float64)
    return -np.sin(a), np.cos(a)


@dataclass(frozen=True)
class GraspRect:
    """An oriented grasp rectangle in pixels (see the module docstring for conventions)."""

    center_row: float
    center_col: float
    angle_rad: float
    width_px: float
    length_px: float

    @classmethod
    def from_row(cls, row: Sequence[float]) -> GraspRect:
        """From [center_row, center_col, angle_rad, width_px, length_px]."""
        return cls(*(float(v) for v in row[:5]))

    def corners(self) -> np.ndarray:
        """(4, 2) corners (row, col), counter-clockwise in (col, -row), i.e. as displayed."""
        ar, ac = finger_axis(self.angle_rad)  # along the width
        br, bc = ac, -ar  # along the jaws: (cos phi, sin phi)
        hw, hl = self.width_px / 2.0, self.length_px / 2.0
        c = np.array([self.center_row, self.center_col])
        u, v = np.array([ar, ac]), np.array([br, bc])
        return np.stack([c - hw * u - hl * v, c + hw * u - hl * v,
                         c + hw * u + hl * v, c - hw * u + hl * v])


@dataclass(frozen=True)
class GraspTargets:
    """GG-CNN training targets, each (H, W) float32: Q, cos 2phi, sin 2phi, width / 150."""

    quality: np.ndarray
    cos2phi: np.ndarray
    sin2phi: np.ndarray
    width: np.ndarray

    def stack(self) -> np.ndarray:
        """(4, H, W) in the networks' output channel order."""
        return np.stack([self.quality, self.cos2phi, self.sin2phi, self.width])


def rect_mask(rect: GraspRect, shape: tuple[int, int], width_fraction: float = 1.0
              ) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) of pixels whose centres lie in ``rect`` (its width scaled by a fraction).

    A pixel centre (r, c) is inside when |u| <= w/2 and |v| <= l/2, with u, v its offsets
    from the centre along the finger axis and the jaws.
    """
    h, w = shape
    hw = rect.width_px * width_fraction / 2.0
    hl = rect.length_px / 2.0
    reach = np.hypot(hw, hl)
    r0, r1 = max(int(np.floor(rect.center_row - reach)), 0), min(int(np.ceil(rect.center_row + reach)), h - 1)
    c0, c1 = max(int(np.floor(rect.center_col - reach)), 0), min(int(np.ceil(rect.center_col + reach)), w - 1)
    if r1 < r0 or c1 < c0:
        return np.zeros(0, np.intp), np.zeros(0, np.intp)
    rr, cc = np.mgrid[r0:r1 + 1, c0:c1 + 1]
    dr, dc = rr - rect.center_row, cc - rect.center_col
    ar, ac = finger_axis(rect.angle_rad)
    u = dr * ar + dc * ac
    v = dr * ac - dc * ar
    eps = 1e-9
    inside = (np.abs(u) <= hw + eps) & (np.abs(v) <= hl + eps)
    return rr[inside], cc[inside]


def draw_targets(grasps: np.ndarray, shape: tuple[int, int],
                 width_scale_px: float = WIDTH_SCALE_PX) -> GraspTargets:
    """GG-CNN targets from grasp rows (M, 5) [center_row, center_col, angle, width, length].

    Each grasp fills the centre third of its rectangle along the width; later grasps
    overwrite earlier ones where they overlap (as GG-CNN's code does). Widths are divided
    by ``width_scale_px`` and clipped to [0, 1].
    """
    grasps = np.asarray(grasps, dtype=np.float64).reshape(-1, 5)
    q = np.zeros(shape, np.float32)
    cos2, sin2, width = np.zeros_like(q), np.zeros_like(q), np.zeros_like(q)
    for row in grasps:
        rect = GraspRect.from_row(row)
        rr, cc = rect_mask(rect, shape, width_fraction=1.0 / 3.0)
        q[rr, cc] = 1.0
        cos2[rr, cc] = np.cos(2.0 * rect.angle_rad)
        sin2[rr, cc] = np.sin(2.0 * rect.angle_rad)
        width[rr, cc] = np.clip(rect.width_px / width_scale_px, 0.0, 1.0)
    return GraspTargets(q, cos2, sin2, width)


def _clip_polygon(subject: np.ndarray, clip: np.ndarray) -> np.ndarray:
    """Sutherland-Hodgman: ``subject`` polygon clipped by convex ``clip`` (both CCW, (n, 2))."""
    out = subject
    for i in range(len(clip)):
        if len(out) == 0:
            break
        a, b = clip[i], clip[(i + 1) % len(clip)]
        edge = b - a
        side = edge[0] * (out[:, 1] - a[1]) - edge[1] * (out[:, 0] - a[0])  # >= 0: inside
        kept = []
        for j in range(len(out)):
            p, q = out[j], out[(j + 1) % len(out)]
            sp, sq = side[j], side[(j + 1) % len(out)]
            if sp >= 0:
                kept.append(p)
            if (sp >= 0) != (sq >= 0):
                kept.append(p + (q - p) * (sp / (sp - sq)))
        out = np.array(kept).reshape(-1, 2)
    return out


def _area(poly: np.ndarray) -> float:
    if len(poly) < 3:
        return 0.0
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _ccw_xy(rect: GraspRect) -> np.ndarray:
    """Corners as (x = col, y = -row), counter-clockwise."""
    c = rect.corners()
    xy = np.stack([c[:, 1], -c[:, 0]], axis=1)
    signed = np.dot(xy[:, 0], np.roll(xy[:, 1], -1)) - np.dot(xy[:, 1], np.roll(xy[:, 0], -1))
    return xy if signed >= 0 else xy[::-1]


def rect_iou(a: GraspRect, b: GraspRect) -> float:
    """Exact intersection-over-union of two grasp rectangles (convex polygon clipping)."""
    pa, pb = _ccw_xy(a), _ccw_xy(b)
    area_a, area_b = _area(pa), _area(pb)
    if area_a <= 0.0 or area_b <= 0.0:
        return 0.0
    inter = _area(_clip_polygon(pa, pb))
    return inter / (area_a + area_b - inter)


def angle_difference_rad(a: float, b: float) -> float:
    """Smallest difference between two grasp angles, which are equal modulo pi: [0, pi/2]."""
    return abs((a - b + np.pi / 2.0) % np.pi - np.pi / 2.0)


#: Jaw sizes a predicted rectangle can be scored with (:func:`grasp_matches`).
JAW_CONVENTIONS = ("predicted", "label")


def grasp_matches(predicted: GraspRect, labels: Sequence[GraspRect], iou_threshold: float = 0.25,
                  angle_threshold_rad: float = np.pi / 6.0, jaw: str = "predicted") -> bool:
    """GG-CNN's rectangle metric: some label within 30 degrees with IoU > 0.25.

    ``jaw``: ``"predicted"`` scores ``predicted`` as it is (from :func:`detect_grasps`: the
    authors' jaw of width / 2); ``"label"`` gives it, against each label, that label's jaw
    (our labels carry the gripper's real jaw), a secondary figure that asks only where, at
    what angle and how wide the prediction is.
    """
    if jaw not in JAW_CONVENTIONS:
        raise ValueError(f"jaw must be one of {list(JAW_CONVENTIONS)}, got {jaw!r}")
    return any(angle_difference_rad(predicted.angle_rad, g.angle_rad) <= angle_threshold_rad
               and rect_iou(replace(predicted, length_px=g.length_px) if jaw == "label" else predicted,
                            g) > iou_threshold
               for g in labels)


#: What became of an image's top grasp (:func:`classify_grasp`), in the order they are tested.
GRASP_OUTCOMES = ("hit", "poor_overlap", "wrong_angle", "off_label")


def classify_grasp(predicted: GraspRect, labels: Sequence[GraspRect], iou_threshold: float = 0.25,
                   angle_threshold_rad: float = np.pi / 6.0) -> str:
    """Why a predicted grasp does or does not match (one of :data:`GRASP_OUTCOMES`).

    ``hit``: it matches (:func:`grasp_matches`); ``poor_overlap``: some overlapping label
    (IoU > 0) has the right angle, but none overlaps by more than the threshold (the centre
    or the width is off); ``wrong_angle``: it overlaps labels, none within the angle
    threshold; ``off_label``: it overlaps no label at all (the network calls graspable what
    the labels do not).
    """
    overlaps = [(rect_iou(predicted, g), angle_difference_rad(predicted.angle_rad, g.angle_rad)
                 <= angle_threshold_rad) for g in labels]
    if any(iou > iou_threshold and angle_ok for iou, angle_ok in overlaps):
        return "hit"
    if any(iou > 0.0 and angle_ok for iou, angle_ok in overlaps):
        return "poor_overlap"
    if any(iou > 0.0 for iou, _ in overlaps):
        return "wrong_angle"
    return "off_label"


def detect_grasps(quality: np.ndarray, angle_rad: np.ndarray, width_px: np.ndarray,
                  num_peaks: int = 1, min_distance_px: int = 20, threshold: float = 0.2,
                  length_ratio: float = 0.5, border_px: int | None = None) -> list[GraspRect]:
    """Grasps at the strongest local maxima of ``quality``, best first.

    Like the authors' evaluation (skimage ``peak_local_max`` with min_distance=20,
    threshold_abs=0.2): a peak is the maximum of its (2 d + 1)^2 window, at least
    ``border_px`` pixels from the border (None: d, skimage's ``exclude_border``), with
    quality >= ``threshold``; its jaw size is width * ``length_ratio``.
    """
    q = np.asarray(quality, dtype=np.float32)
    d = int(min_distance_px)
    b = d if border_px is None else int(border_px)
    local_max = cv2.dilate(q, np.ones((2 * d + 1, 2 * d + 1), np.uint8),
                           borderType=cv2.BORDER_REPLICATE)
    peaks = (q >= local_max) & (q >= threshold)
    if b > 0:
        peaks[:b], peaks[-b:], peaks[:, :b], peaks[:, -b:] = False, False, False, False
    rows, cols = np.nonzero(peaks)
    order = np.argsort(-q[rows, cols], kind="stable")
    found: list[GraspRect] = []
    for k in order:
        r, c = int(rows[k]), int(cols[k])
        if any(abs(r - g.center_row) <= d and abs(c - g.center_col) <= d for g in found):
            continue  # a plateau: keep one peak per window
        w = float(width_px[r, c])
        found.append(GraspRect(r, c, float(angle_rad[r, c]), w, w * length_ratio))
        if len(found) == num_peaks:
            break
    return found


def iou_accuracy(predictions: Sequence[Sequence[GraspRect]],
                 labels: Sequence[Sequence[GraspRect]], **match_kwargs) -> float:
    """Fraction of images whose best predicted grasp matches a label (no grasp: a miss)."""
    if len(predictions) != len(labels):
        raise ValueError(f"iou_accuracy: {len(predictions)} predictions for {len(labels)} images")
    if not labels:
        return float("nan")
    hits = sum(bool(p) and grasp_matches(p[0], ls, **match_kwargs)
               for p, ls in zip(predictions, labels))
    return hits / len(labels)
