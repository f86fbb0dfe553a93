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
from pathlib import Path

import numpy as np

from mvp_tasks.datatypes import ExecutableChoice, ExecutionRule, Grasp, HeightField, YawOption
from mvp_tasks.validation import check_choice

#: Which parts of the hand a grasp keeps clear of the observed surface (the fixtures: always the whole hand).
SURFACE_PARTS = ("hand", "fingers")
#: How far a blocked opening widens at a time, per ``ExecutionRule.opening_fallback``: straight to
#: the full opening, 1 cm (each finger one more 5 mm map cell out), or not at all.
OPENING_STEPS_M = {"full": np.inf, "steps": 0.01, "none": 0.0}
OPENING_FALLBACKS = tuple(OPENING_STEPS_M)
#: ... and every choice :func:`lowest_tcp_height` takes: "rigid", the parts fixed to the hand (a
#: push, whose fingers touch the surface).
CLEARANCE_PARTS = (*SURFACE_PARTS, "rigid")
#: A grasp whose fingertips end within this of the lowest the floor allows still grips a flat object.
FLOOR_TOLERANCE_M = 0.005
#: The Panda hand's footprint, written from the robot's collision shapes (a simulator test checks
#: it against them), for what reads the hand without a simulator: the grasp labels.
PANDA_HAND_FILE = Path(__file__).with_name("panda_hand.npz")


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
        xy, dz = self.footprints(np.array([angle_rad]), np.array([opening_m]))
        return xy[0], dz

    def footprints(self, angle_rad: np.ndarray, opening_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`footprint` of K grasps at once: xy offsets (K, N + M, 2) and dz (N + M,)."""
        angle_rad = np.asarray(angle_rad, dtype=np.float64).reshape(-1, 1)
        shift = self.finger_side * 0.5 * (np.asarray(opening_m, dtype=np.float64).reshape(-1, 1)
                                          - self.reference_opening_m)
        x = np.concatenate([np.broadcast_to(self.rigid_xy[:, 0], (len(angle_rad), len(self.rigid_xy))),
                            self.finger_xy[:, 0] + shift], axis=1)
        y = np.concatenate([self.rigid_xy[:, 1], self.finger_xy[:, 1]])[None]
        c, s = np.cos(angle_rad), np.sin(angle_rad)
        return np.stack([x * c - y * s, x * s + y * c], axis=-1), np.concatenate([self.rigid_dz, self.finger_dz])

    def subsample(self, every: int) -> HandShape:
        """Every ``every``-th sample of each part kind and the fingertips' lowest: a shape whose raise
        never exceeds this one's (a maximum over fewer samples) and whose ``fingertip_dz`` is this
        one's, for a cheap necessary test before the exact one."""
        fingers = np.union1d(np.arange(0, len(self.finger_dz), every), [np.argmin(self.finger_dz)])
        return HandShape(self.rigid_xy[::every], self.rigid_dz[::every], self.finger_xy[fingers],
                         self.finger_dz[fingers], self.finger_side[fingers], self.reference_opening_m)

    def rigid_only(self) -> HandShape:
        """The parts fixed to the hand alone (no finger samples): what no opening moves."""
        return replace(self, finger_xy=np.zeros((0, 2)), finger_dz=np.zeros(0), finger_side=np.zeros(0))

    def fingers_only(self) -> HandShape:
        """The fingers alone (no rigid samples)."""
        return replace(self, rigid_xy=np.zeros((0, 2)), rigid_dz=np.zeros(0))

    @property
    def fingertip_dz(self) -> float:
        """The fingers' lowest point relative to the TCP (negative: below it)."""
        return float(np.min(self.finger_dz))

    def save(self, path) -> None:
        """Write the shape to an ``.npz`` file (:meth:`load` reads it back exactly)."""
        np.savez_compressed(path, **{f: np.asarray(getattr(self, f)) for f in self.__dataclass_fields__})

    @classmethod
    def load(cls, path=None) -> HandShape:
        """A shape written by :meth:`save`; default: the Panda hand of ClutterBin-v1 (:data:`PANDA_HAND_FILE`)."""
        with np.load(PANDA_HAND_FILE if path is None else path) as data:
            return cls(**{f: (float(data[f]) if f == "reference_opening_m" else data[f].copy())
                          for f in cls.__dataclass_fields__})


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
    return float(lowest_tcp_heights(hand, field, np.asarray(xy, dtype=np.float64).reshape(1, -1)[:, :2],
                                    [angle_rad], [opening_m], fixture_clearance_m, surface_clearance_m,
                                    surface_parts)[0])


def lowest_tcp_heights(hand: HandShape, field: HeightField, xy: np.ndarray, angle_rad, opening_m,
                       fixture_clearance_m: float = 0.005, surface_clearance_m: float = 0.0,
                       surface_parts: str = "hand", chunk: int = 256) -> np.ndarray:
    """:func:`lowest_tcp_height` of K grasps at once: ``xy`` (K, 2), ``angle_rad`` and
    ``opening_m`` (K,); the same numbers, ``chunk`` grasps at a time."""
    if surface_parts not in CLEARANCE_PARTS:
        raise ValueError(f"surface_parts must be one of {CLEARANCE_PARTS}, got {surface_parts!r}")
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    angle_rad = np.broadcast_to(np.asarray(angle_rad, dtype=np.float64), len(xy))
    opening_m = np.broadcast_to(np.asarray(opening_m, dtype=np.float64), len(xy))
    out = np.empty(len(xy))
    rigid = len(hand.rigid_xy)
    for a in range(0, len(xy), chunk):
        sl = slice(a, a + chunk)
        offsets, dz = hand.footprints(angle_rad[sl], opening_m[sl])
        points = (offsets + xy[sl, None, :]).reshape(-1, 2)
        clear = field.fixtures_at(points).reshape(offsets.shape[:2]) + fixture_clearance_m
        surface = field.surface_at(points).reshape(offsets.shape[:2]) + surface_clearance_m
        if surface_parts == "fingers":
            surface[:, :rigid] = -np.inf
        elif surface_parts == "rigid":
            surface[:, rigid:] = -np.inf
        out[sl] = np.max(np.maximum(clear, surface) - dz, axis=1)
    return out


def yaw_options(hand: HandShape, field: HeightField | None, xy, tcp_z_m: float, angle_rad: float, opening_m: float,
                min_tcp_height_m: float = 0.0, fixture_clearance_m: float = 0.005,
                surface_parts: str = "hand", surface_clearance_m: float = 0.0) -> tuple[YawOption, YawOption]:
    """Both equivalent yaws of a grasp (``angle_rad``, ``angle_rad + pi``: a parallel gripper is
    symmetric, the hand and its camera are not), each with how far the TCP asked to ``tcp_z_m``
    must rise to clear ``field`` at ``opening_m`` and stay above ``min_tcp_height_m``; with no
    field, only that height counts."""
    yaws, raised = _yaw_raises(hand, field, np.asarray(xy, dtype=np.float64).reshape(1, -1)[:, :2], [angle_rad],
                               [opening_m], [tcp_z_m], min_tcp_height_m, fixture_clearance_m, surface_parts,
                               surface_clearance_m)
    return tuple(YawOption(float(y), float(r)) for y, r in zip(yaws[0], raised[0]))


def _yaw_raises(hand: HandShape, field: HeightField | None, xy: np.ndarray, angle_rad, opening_m, tcp_z_m,
                min_tcp_height_m: float, fixture_clearance_m: float, surface_parts: str,
                surface_clearance_m: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`yaw_options` of K grasps: the yaws (K, 2), ``angle_rad`` and ``angle_rad + pi``, and
    the raise each needs (K, 2)."""
    angle_rad = np.asarray(angle_rad, dtype=np.float64).reshape(-1)
    yaws = np.stack([angle_rad, angle_rad + np.pi], axis=1)
    need = np.full(yaws.shape, float(min_tcp_height_m))
    if field is not None:
        lowest = lowest_tcp_heights(hand, field, np.repeat(xy, 2, axis=0), yaws.reshape(-1),
                                    np.repeat(np.asarray(opening_m, dtype=np.float64).reshape(-1), 2),
                                    fixture_clearance_m, surface_clearance_m, surface_parts)
        need = np.maximum(need, lowest.reshape(-1, 2))
    return yaws, np.maximum(0.0, need - np.asarray(tcp_z_m, dtype=np.float64).reshape(-1, 1))


@dataclass(frozen=True)
class GraspHeights:
    """:func:`grasp_heights` of K grasps (arrays (K,)): whether each is ``executable``, the TCP
    height it is executed at (``tcp_z_m``: asked, plus the least raise), the ``opening_m`` and the
    ``yaw_rad`` that need the least raise."""

    executable: np.ndarray
    tcp_z_m: np.ndarray
    opening_m: np.ndarray
    yaw_rad: np.ndarray


def grasp_heights(hand: HandShape, field: HeightField, center_xyz: np.ndarray, angle_rad: np.ndarray,
                  width_m: np.ndarray, rule: ExecutionRule | None = None) -> GraspHeights:
    """The decision :func:`choose_executable` takes for each of K grasps, all at once.

    A grasp's ``center_xyz`` (K, 3) is the surface; the TCP is asked to go ``grasp_depth_m`` below
    it, and may be raised (to clear walls, floor and surface) as long as the fingertips (the
    fingers' lowest point, ``hand.fingertip_dz`` below the TCP) still reach ``min_grip_depth_m``
    below the surface, or come within ``FLOOR_TOLERANCE_M`` of the lowest the floor lets them
    (``min_tcp_height_m``): a flat object is gripped as low as it goes. Each grasp is tried at its
    two equivalent yaws (a parallel gripper is symmetric, the hand and its camera are not) and with
    the fingers opened to its width plus ``width_margin_m``, then, while the fingers would come down
    on something, wider by ``rule.opening_fallback``: to ``max_opening_m`` (``"full"``), or
    1 cm at a time up to it (``"steps"``), or not (``"none"``); of equal raises the
    narrower opening is kept. ``rule``: default
    ``ExecutionRule()``, the configs' defaults.
    """
    rule = ExecutionRule() if rule is None else rule
    step = OPENING_STEPS_M[check_choice("opening_fallback", rule.opening_fallback, OPENING_FALLBACKS)]
    center_xyz = np.asarray(center_xyz, dtype=np.float64).reshape(-1, 3)
    angle_rad = np.asarray(angle_rad, dtype=np.float64).reshape(-1)
    asked = center_xyz[:, 2] - rule.grasp_depth_m
    highest = np.maximum(center_xyz[:, 2] - rule.min_grip_depth_m - hand.fingertip_dz,
                         rule.min_tcp_height_m + FLOOR_TOLERANCE_M)

    def raises(shape: HandShape, opening: np.ndarray, which: np.ndarray) -> np.ndarray:
        return _yaw_raises(shape, field, center_xyz[which, :2], angle_rad[which], opening[which], asked[which],
                           rule.min_tcp_height_m, rule.fixture_clearance_m, rule.surface_parts,
                           rule.surface_clearance_m)[1]

    def least(raised: np.ndarray, which: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        second = raised[:, 1] < raised[:, 0] - 1e-9
        return np.where(second, raised[:, 1], raised[:, 0]), angle_rad[which] + np.where(second, np.pi, 0.0)

    # the whole hand's raise is the larger of its rigid parts' (the same at every opening) and its
    # fingers': only the fingers are checked again at a wider opening
    rigid, fingers = hand.rigid_only(), hand.fingers_only()
    opening = np.minimum(np.asarray(width_m, dtype=np.float64).reshape(-1) + rule.width_margin_m, rule.max_opening_m)
    every = np.arange(len(asked))
    rigid_raised = raises(rigid, opening, every)
    raised, yaw = least(np.maximum(rigid_raised, raises(fingers, opening, every)), every)
    tried = opening.copy()
    while step > 0:
        # the grasps not yet executable try the next wider opening
        wider = np.minimum(tried + step, rule.max_opening_m)
        retry = np.flatnonzero((asked + raised > highest + 1e-9) & (wider > tried + 1e-12))
        if not len(retry):
            break
        tried[retry] = wider[retry]
        raised_wide, yaw_wide = least(np.maximum(rigid_raised[retry], raises(fingers, wider, retry)), retry)
        better = raised_wide < raised[retry] - 1e-9
        take = retry[better]
        raised[take], yaw[take], opening[take] = raised_wide[better], yaw_wide[better], wider[take]
    return GraspHeights(asked + raised <= highest + 1e-9, asked + raised, opening, yaw)


def choose_executable(candidates: Iterable[Grasp], hand: HandShape, field: HeightField,
                      rule: ExecutionRule | None = None, chunk: int = 16) -> ExecutableChoice | None:
    """The first candidate (best first) the hand can execute (:func:`grasp_heights`, ``chunk``
    candidates at a time), else the best one flagged not executable; None when there is no candidate."""
    rule = ExecutionRule() if rule is None else rule
    candidates = list(candidates)
    if not candidates:
        return None
    for a in range(0, len(candidates), chunk):
        block = candidates[a:a + chunk]
        heights = grasp_heights(hand, field, np.array([g.center_xyz for g in block]),
                                np.array([g.angle_rad for g in block]), np.array([g.width_m for g in block]), rule)
        hits = np.flatnonzero(heights.executable)
        if len(hits):
            return _as_choice(block[hits[0]], a + int(hits[0]), float(heights.opening_m[hits[0]]), True, hand,
                              field, rule)
        if a == 0:
            fallback = (block[0], float(heights.opening_m[0]))
    return _as_choice(fallback[0], 0, fallback[1], False, hand, field, rule)


def _as_choice(grasp: Grasp, rank: int, opening_m: float, executable: bool, hand: HandShape, field: HeightField,
               rule: ExecutionRule) -> ExecutableChoice:
    """The :class:`ExecutableChoice` of a decided grasp: both yaws at its opening, each with its raise."""
    tcp_xyz = grasp.center_xyz - np.array([0.0, 0.0, rule.grasp_depth_m])
    yaws = yaw_options(hand, field, grasp.center_xyz, tcp_xyz[2], grasp.angle_rad, opening_m, rule.min_tcp_height_m,
                       rule.fixture_clearance_m, rule.surface_parts, rule.surface_clearance_m)
    return ExecutableChoice(grasp, rank, tcp_xyz, opening_m, yaws, executable)
