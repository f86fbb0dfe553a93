"""A push when no grasp is left (beyond the paper): which way to drag an object, and whether the hand fits.

Danielczuk et al. (2018) push "when grasps are not available"; their linear pushes raised the
chance of a later grasp by more than 15 %. Here the closed fingertips come down on the top of
the object under the map's best (unexecutable) grasp (or, when the map has no cell to pick, the
highest object it saw: :func:`highest_top`), press ``press_m`` into it and drag it
``distance_m`` along the floor, the way that frees it, read from the observed height field:

- **off a wall**: within ``near_wall_m`` of one wall, straight away from it;
- **out of a corner**: within it of two, along the corner's bisector;
- **apart from a packed neighbour**: elsewhere, away from the height-weighted centre of what
  stands higher than the floor in a ring around it (``ring_m``); toward the bin's centre when
  nothing does.

Candidate directions are that one, then turned by 45 and 90 degrees either way; the first the
hand clears is taken, the fingertips landing on the object's top at the grasp's centre or up to
2 cm ahead of it (a finger at the centre of an object against a wall may overhang the wall). A push is checked for clearance like a grasp (``arm.clearance``), at every
``step_m`` of its path: the whole hand clears the walls and floor by ``fixture_clearance_m``,
and the parts fixed to the hand (palm, wrist, camera) clear the observed surface; the fingers
may touch it, since they do the pushing. numpy only.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from mvp_tasks.arm.clearance import HandShape, lowest_tcp_height
from mvp_tasks.datatypes import HeightField, PushChoice

#: The directions tried, as turns (degrees) of the preferred one, in order.
TURNS_DEG = (0.0, 45.0, -45.0, 90.0, -90.0)
#: How far ahead of the object's observed top (along the push) the fingertips may come down.
START_OFFSETS_M = (0.0, 0.01, 0.02)


def preferred_direction(field: HeightField, xy, near_wall_m: float = 0.05, ring_m: tuple[float, float] = (0.03, 0.08),
                        floor_margin_m: float = 0.01) -> tuple[np.ndarray, str]:
    """The way that frees the object at ``xy`` (a unit (2,) vector) and why (see the module)."""
    xy = np.asarray(xy, dtype=np.float64)[:2]
    rel = xy - np.asarray(field.bin_center_xy)
    inward = np.where(rel > field.bin_half_m - near_wall_m, -1.0, 0.0) + np.where(
        rel < -(field.bin_half_m - near_wall_m), 1.0, 0.0)
    walls = int(np.count_nonzero(inward))
    if walls:
        return inward / np.linalg.norm(inward), "wall" if walls == 1 else "corner"
    if field.heights_m is not None:
        xs, ys = field.grid.cell_centers_m()
        offsets = np.stack(np.meshgrid(xs - xy[0], ys - xy[1], indexing="ij"), axis=-1)
        distance = np.linalg.norm(offsets, axis=-1)
        height = np.nan_to_num(field.heights_m, nan=0.0)
        around = (distance >= ring_m[0]) & (distance <= ring_m[1]) & (height > floor_margin_m)
        weight = height[around]
        if weight.sum() > 0:
            centre = (weight[:, None] * offsets[around]).sum(0) / weight.sum()
            if np.linalg.norm(centre) > 1e-9:
                return -centre / np.linalg.norm(centre), "neighbour"
    to_centre = -rel
    norm = np.linalg.norm(to_centre)
    return (to_centre / norm if norm > 1e-9 else np.array([1.0, 0.0])), "open"


def highest_top(field: HeightField) -> np.ndarray | None:
    """The centre (2,) of the cell with the highest observed surface inside the bin, more than
    the wall margin from its walls (``HeightField.is_wall``) and above the floor
    (``HeightField.is_bare``): the object to push when the map has no cell to pick; None when
    nothing is seen there."""
    if field.heights_m is None:
        return None
    xs, ys = field.grid.cell_centers_m()
    xy = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    top = field.heights_m.reshape(-1)
    seen = np.isfinite(top)
    ok = np.flatnonzero(seen & ~field.is_wall(xy) & ~field.is_bare(np.c_[xy, np.where(seen, top, 0.0)]))
    return None if not len(ok) else xy[ok[np.argmax(top[ok])]]


def push_clearance_height(hand: HandShape, field: HeightField, xy, yaw_rad: float, opening_m: float,
                          fixture_clearance_m: float = 0.005) -> float:
    """The lowest TCP height at which the hand at ``xy``, ``yaw_rad`` and ``opening_m`` clears the
    walls and floor (all of it) and the observed surface (the parts fixed to the hand)."""
    return lowest_tcp_height(hand, field, xy, yaw_rad, opening_m, fixture_clearance_m, 0.0, surface_parts="rigid")


def choose_push(hand: HandShape, field: HeightField, xy, distance_m: float, press_m: float, opening_m: float,
                min_tcp_height_m: float, fixture_clearance_m: float = 0.005, step_m: float = 0.01,
                near_wall_m: float = 0.05) -> PushChoice | None:
    """The push that frees the object whose observed top is at ``xy`` (see the module), or None when
    nothing was seen there or the hand clears none of the directions. The fingertips (the fingers'
    lowest point) are asked to go ``press_m`` below the observed top, the TCP never below
    ``min_tcp_height_m`` nor where the hand would come within ``fixture_clearance_m`` of the floor;
    they come down at ``xy`` or up to :data:`START_OFFSETS_M` ahead of it, where the observed top is
    still within ``press_m`` of it (on the same object, away from the wall behind it); each
    direction is tried at the two yaws that put the finger axis across it, the hand closed to
    ``opening_m``."""
    xy = np.asarray(xy, dtype=np.float64)[:2]
    top = float(field.surface_at(xy[None])[0])
    if not np.isfinite(top):
        return None
    over_floor = push_clearance_height(hand, replace(field, heights_m=None, grid=None), field.bin_center_xy, 0.0,
                                       opening_m, fixture_clearance_m)  # the fingertips' least height
    tcp_z = max(top - press_m - float(np.min(hand.finger_dz)), min_tcp_height_m, over_floor)
    preferred, why = preferred_direction(field, xy, near_wall_m)
    steps = np.linspace(0.0, distance_m, max(2, int(np.ceil(distance_m / step_m)) + 1))
    for turn in np.radians(TURNS_DEG):
        c, s = np.cos(turn), np.sin(turn)
        direction = np.array([c * preferred[0] - s * preferred[1], s * preferred[0] + c * preferred[1]])
        across = float(np.arctan2(direction[1], direction[0]) + np.pi / 2)
        for offset in START_OFFSETS_M:
            start = xy + offset * direction
            if abs(float(field.surface_at(start[None])[0]) - top) > press_m:
                break
            path = start + steps[:, None] * direction
            for yaw in (across, across + np.pi):
                if all(push_clearance_height(hand, field, p, yaw, opening_m, fixture_clearance_m) <= tcp_z + 1e-9
                       for p in path):
                    return PushChoice(start, direction, float(distance_m), float(tcp_z), float(np.mod(yaw, 2 * np.pi)),
                                      why)
    return None
