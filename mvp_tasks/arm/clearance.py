"""Will the hand fit? The lowest height a top-down grasp can go to without striking what lies below.

A top-down grasp puts the TCP (the fingertips' centre) at a point with the finger axis at an
angle about world z. The hand's collision shapes, seen from above, cover a footprint; each
footprint sample carries the height of the shape's lowest point above the TCP (negative: below
it). Under the footprint lies a :class:`HeightField`: the bin's walls (outside the inner square)
and the floor, with the observed surface inside (the grid map's mean height per cell). The
TCP must be high enough that every sample clears the field under it:

    z_tcp >= max_s (max(fixture(xy_s) + fixture clearance, surface(xy_s) + surface clearance) - dz_s)

:func:`lowest_tcp_height` gives that height; :func:`choose_executable` walks a ranked list of
candidate grasps and keeps the first whose fingertips still reach ``min_grip_depth_m`` below the
surface after being raised that far. numpy only (the simulator adapter builds the
:class:`HandShape` from the robot's collision shapes).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np

from mvp_tasks.datatypes import ExecutableChoice, Grasp, HeightField, YawOption

#: Which parts of the hand a grasp keeps clear of the observed surface (the fixtures: always the whole hand).
SURFACE_PARTS = ("hand", "fingers")
#: ... and every choice :func:`lowest_tcp_height` takes: "rigid", the parts fixed to the hand (a
#: push, whose fingers touch the surface).
CLEARANCE_PARTS = (*SURFACE_PARTS, "rigid")
#: A grasp whose fingertips end within this of the lowest the floor allows still grips a flat object.
FLOOR_TOLERANCE_M = 0.005


@dataclass(frozen=True)
class HandShape:
    """The hand's footprint for a grasp at angle 0 (finger axis along world +x), TCP at the origin.

    ``rigid_xy`` (N, 2) and ``rigid_dz`` (N,): samples under the parts fixed to the hand (palm,
    wrist, camera) and the height of their part's lowest point above the TCP;
    ``finger_xy`` (M, 2), ``finger_dz`` (M,): the same for the two fingers at the opening
    ``reference_opening_m``; ``finger_side`` (M,) +-1: which way along the finger axis each
    sample moves as the hand opens (by half the change of the opening).
    """

    rigid_xy: np.ndarray
    rigid_dz: np.ndarray
    finger_xy: np.ndarray
    finger_dz: np.ndarray
    finger_side: np.ndarray
    reference_opening_m: float

    def footprint(self, angle_rad: float, opening_m: float) -> tuple[np.ndarray, np.ndarray]:
        """(xy offsets (N + M, 2) from the TCP in the world, dz (N + M,)) at this angle and opening."""
        fingers = self.finger_xy.copy()
        fingers[:, 0] += self.finger_side * 0.5 * (opening_m - self.reference_opening_m)
        xy = np.concatenate([self.rigid_xy, fingers])
        c, s = np.cos(angle_rad), np.sin(angle_rad)
        return xy @ np.array([[c, s], [-s, c]]), np.concatenate([self.rigid_dz, self.finger_dz])


def footprint_samples(points_xyz: np.ndarray, spacing_m: float = 0.004) -> tuple[np.ndarray, np.ndarray]:
    """Samples (K, 2) over the xy convex hull of one convex shape's points (world offsets), every
    ``spacing_m`` and at its corners, each with the shape's lowest z (K,): a conservative prism."""
    p = np.asarray(points_xyz, dtype=np.float64)
    lo, hi = p[:, :2].min(0), p[:, :2].max(0)
    axes = [np.linspace(lo[i], hi[i], max(2, int(np.ceil((hi[i] - lo[i]) / spacing_m)) + 1)) for i in range(2)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 2)
    hull = _convex_hull_2d(p[:, :2])
    if len(hull) >= 3:
        edges = np.roll(hull, -1, axis=0) - hull
        cross = edges[None, :, 0] * (grid[:, None, 1] - hull[None, :, 1]) - edges[None, :, 1] * (
            grid[:, None, 0] - hull[None, :, 0])
        grid = grid[np.all(cross >= -1e-9, axis=1)]
    xy = np.concatenate([hull, grid])
    return xy, np.full(len(xy), p[:, 2].min())


def _convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (monotone chain) of (N, 2) points."""
    pts = np.unique(np.round(points, 9), axis=0)
    if len(pts) < 3:
        return pts

    def turn(o, a, b) -> float:  # z of (a - o) x (b - o): > 0 for a left turn
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def half(seq):
        out: list = []
        for q in seq:
            while len(out) >= 2 and turn(out[-2], out[-1], q) <= 0:
                out.pop()
            out.append(q)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def lowest_tcp_height(hand: HandShape, field: HeightField, xy, angle_rad: float, opening_m: float,
                      fixture_clearance_m: float = 0.005, surface_clearance_m: float = 0.0,
                      surface_parts: str = "hand") -> float:
    """The lowest TCP height at which the hand at ``xy`` (world), ``angle_rad`` and ``opening_m``
    clears the fixtures (walls and floor) by ``fixture_clearance_m`` and the observed surface by
    ``surface_clearance_m``: the whole hand's (``surface_parts="hand"``), only the fingers'
    (``"fingers"``: the palm may push what it meets aside, as it does the fixtures never) or only
    the parts fixed to the hand (``"rigid"``: the fingers may touch it)."""
    if surface_parts not in CLEARANCE_PARTS:
        raise ValueError(f"surface_parts must be one of {CLEARANCE_PARTS}, got {surface_parts!r}")
    offsets, dz = hand.footprint(angle_rad, opening_m)
    points = offsets + np.asarray(xy, dtype=np.float64)[:2]
    clear = field.fixtures_at(points) + fixture_clearance_m
    surface = field.surface_at(points) + surface_clearance_m
    if surface_parts == "fingers":
        surface[: len(hand.rigid_xy)] = -np.inf
    elif surface_parts == "rigid":
        surface[len(hand.rigid_xy):] = -np.inf
    return float(np.max(np.maximum(clear, surface) - dz))


def yaw_options(hand: HandShape, field: HeightField | None, xy, tcp_z_m: float, angle_rad: float, opening_m: float,
                min_tcp_height_m: float = 0.0, fixture_clearance_m: float = 0.005,
                surface_parts: str = "hand") -> tuple[YawOption, YawOption]:
    """Both equivalent yaws of a grasp (``angle_rad``, ``angle_rad + pi``: a parallel gripper is
    symmetric, the hand and its camera are not), each with how far the TCP asked to ``tcp_z_m``
    must rise to clear ``field`` at ``opening_m`` and stay above ``min_tcp_height_m``; with no
    field, only that height counts."""
    options = []
    for yaw in (angle_rad, angle_rad + np.pi):
        need = min_tcp_height_m
        if field is not None:
            need = max(need, lowest_tcp_height(hand, field, xy, yaw, opening_m, fixture_clearance_m, 0.0,
                                               surface_parts))
        options.append(YawOption(float(yaw), float(max(0.0, need - tcp_z_m))))
    return tuple(options)


def choose_executable(candidates: Iterable[Grasp], hand: HandShape, field: HeightField, grasp_depth_m: float,
                      min_grip_depth_m: float, width_margin_m: float, max_opening_m: float,
                      min_tcp_height_m: float = 0.0, fixture_clearance_m: float = 0.005,
                      surface_parts: str = "hand") -> ExecutableChoice | None:
    """The first candidate (best first) the hand can execute, else the best one flagged not executable.

    A candidate's ``center_xyz`` is the observed surface; the TCP is asked to go
    ``grasp_depth_m`` below it, and may be raised (to clear walls, floor and surface) as long
    as the fingertips (the fingers' lowest point, ``hand.finger_dz.min()`` below the TCP) still
    reach ``min_grip_depth_m`` below the surface, or come within ``FLOOR_TOLERANCE_M`` of the
    lowest the floor lets them (``min_tcp_height_m``): a flat object is gripped as low as it goes.
    Each candidate is tried at its two equivalent yaws (a parallel gripper is symmetric, the hand
    and its camera are not) and with the fingers opened to its width plus ``width_margin_m``, then
    (when the fingers would come down on the object) to ``max_opening_m``; ``surface_parts``: see
    :func:`lowest_tcp_height`. None when there is no candidate.
    """
    fallback = None
    fingertip_dz = float(np.min(hand.finger_dz))
    for rank, grasp in enumerate(candidates):
        tcp_xyz = grasp.center_xyz - np.array([0.0, 0.0, grasp_depth_m])
        highest = max(grasp.center_xyz[2] - min_grip_depth_m - fingertip_dz, min_tcp_height_m + FLOOR_TOLERANCE_M)
        best = None
        for opening in dict.fromkeys((min(grasp.width_m + width_margin_m, max_opening_m), max_opening_m)):
            yaws = yaw_options(hand, field, grasp.center_xyz, tcp_xyz[2], grasp.angle_rad, opening,
                               min_tcp_height_m, fixture_clearance_m, surface_parts)
            choice = ExecutableChoice(grasp, rank, tcp_xyz, float(opening), yaws, False)
            if best is None or choice.raised_m < best.raised_m - 1e-9:
                best = choice
            if tcp_xyz[2] + best.raised_m <= highest + 1e-9:
                break
        best = replace(best, executable=bool(tcp_xyz[2] + best.raised_m <= highest + 1e-9))
        if best.executable:
            return best
        fallback = fallback or best
    return fallback
