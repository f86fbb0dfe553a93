"""Judging an executed grasp against the scene's ground truth. numpy only.

``wall_margin_m``: how far a grasp centre lies from the nearest inner wall of the bin.
``match_ground_truth``: the ground-truth grasp (``perception.train.labels.WorldGrasps``) that an
executed grasp matches, if any: its centre within ``max_offset_m`` horizontally, its finger
axis within ``max_angle_deg`` (mod 180 deg), and the fingers opened at least as wide as the
ground-truth grasp's contacts are apart. ``unmatched_because``: why a grasp matches none.
"""

from __future__ import annotations

import numpy as np

from mvp_tasks.perception.train.labels import WorldGrasps


def wall_margin_m(xy, bin_half_m: float, bin_center_xy=(0.0, 0.0)) -> float:
    """Distance (m) from ``xy`` to the nearest inner wall face of a square bin; negative outside."""
    rel = np.abs(np.asarray(xy, dtype=np.float64).reshape(-1)[:2] - np.asarray(bin_center_xy, dtype=np.float64))
    return float(bin_half_m - rel.max())


#: Why an executed grasp matches no ground-truth grasp (``unmatched_because``), the first that holds:
#: no object under its centre; that object has no ground-truth grasp; none lies within the offset;
#: none of those is at its angle; none of those fits the opening.
UNMATCHED_REASONS = ("no_object", "object_unlabelled", "offset", "angle", "opening")


def _tests(center_xy, angle_rad: float, opening_m: float, truth: WorldGrasps, max_offset_m: float,
           max_angle_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Each ground-truth grasp's horizontal offset from the executed grasp's centre, and whether it
    passes each of the three tests: within ``max_offset_m``, its axis within ``max_angle_deg``, and
    no wider than ``opening_m``."""
    xy = np.asarray(center_xy, dtype=np.float64).reshape(-1)[:2]
    offset = np.linalg.norm(truth.center_m[:, :2] - xy, axis=1)
    turn = np.abs(np.mod(truth.angle_rad - angle_rad + np.pi / 2, np.pi) - np.pi / 2)
    return offset, offset <= max_offset_m, turn <= np.deg2rad(max_angle_deg), truth.width_m <= opening_m


def unmatched_because(center_xy, angle_rad: float, opening_m: float, truth: WorldGrasps, target: int | None,
                      max_offset_m: float = 0.01, max_angle_deg: float = 30.0) -> str | None:
    """Why the executed grasp matches none of ``truth`` (one of :data:`UNMATCHED_REASONS`), or None
    when it matches one (:func:`match_ground_truth`, the same tolerances). ``target``: the index of
    the object under its centre, or None."""
    _, near, aligned, fits = _tests(center_xy, angle_rad, opening_m, truth, max_offset_m, max_angle_deg)
    if np.any(near & aligned & fits):
        return None
    if target is None:
        return "no_object"
    if not np.any(truth.object_index == target):
        return "object_unlabelled"
    return "offset" if not near.any() else "angle" if not np.any(near & aligned) else "opening"


def match_ground_truth(center_xy, angle_rad: float, opening_m: float, truth: WorldGrasps,
                       max_offset_m: float = 0.01, max_angle_deg: float = 30.0) -> int | None:
    """Index into ``truth`` of the nearest ground-truth grasp the executed grasp matches, or None."""
    offset, near, aligned, fits = _tests(center_xy, angle_rad, opening_m, truth, max_offset_m, max_angle_deg)
    candidates = np.flatnonzero(near & aligned & fits)
    return int(candidates[np.argmin(offset[candidates])]) if len(candidates) else None
