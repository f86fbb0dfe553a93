"""Where each object of a pile is: in the pick bin, delivered to the drop bin, on the robot, or
out of both bins (and where); and how an object left in the bin lies. numpy only, so the
experiment and its reports share the vocabulary without the simulator.

The task (``ClutterBinEnv.object_fates``) classifies its objects with :func:`classify_fates`; the
pick loop records the fates after every attempt and at a pile's end (``experiment.pick_loop``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import StrEnum

import numpy as np


class Fate(StrEnum):
    """Where an object is, in the order reports list them."""

    IN_BIN = "in_bin"
    DELIVERED = "delivered"
    #: touching a robot link, wherever it is (a ring round a finger, say)
    ON_ROBOT = "on_robot"
    #: resting on a pick bin wall or rim, outside its inside
    PICK_BIN_WALL = "pick_bin_wall"
    DROP_BIN_WALL = "drop_bin_wall"
    FLOOR = "floor"
    ELSEWHERE = "elsewhere"
    #: parked off-stage while the pile settled (``pile_report.removed``): never part of the pile
    REMOVED = "removed"


#: The values of :class:`Fate`; the ones an object of the pile can have leave out ``removed``.
FATES = tuple(f.value for f in Fate)
PILE_FATES = tuple(f.value for f in Fate if f is not Fate.REMOVED)
#: The fates outside both bins.
OUT_OF_BOTH = (Fate.ON_ROBOT, Fate.PICK_BIN_WALL, Fate.DROP_BIN_WALL, Fate.FLOOR, Fate.ELSEWHERE)


@dataclass(frozen=True)
class BinFootprint:
    """A bin's inside and walls. An object is *inside* when its centre lies within the inner square
    and between the floor (5 mm below it, for rounding) and 10 cm above the walls' top: what the
    task has always counted as in a bin. It is *on a wall* when it lies over the walls' outer
    square (widened by ``rim_margin_m``), as low, and is not inside."""

    center_xy: tuple[float, float]
    inner_m: float
    wall_thickness_m: float
    wall_height_m: float
    rim_margin_m: float = 0.02

    def holds(self, positions: np.ndarray) -> np.ndarray:
        """(N,) bool: the object centres ``positions`` (N, 3) inside the bin."""
        return self._within(positions, self.inner_m / 2)

    def over_walls(self, positions: np.ndarray) -> np.ndarray:
        """(N,) bool: centres over the bin's outer square (walls included, widened by the margin)."""
        return self._within(positions, self.inner_m / 2 + self.wall_thickness_m + self.rim_margin_m)

    def _within(self, positions: np.ndarray, half_m: float) -> np.ndarray:
        p = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
        inside_xy = np.all(np.abs(p[:, :2] - np.asarray(self.center_xy)) <= half_m, axis=1)
        return inside_xy & (p[:, 2] > -0.005) & (p[:, 2] < self.wall_height_m + 0.1)


def carried_objects(on_robot, touches: dict[int, set]) -> frozenset[int]:
    """The objects the robot alone holds up. ``on_robot``: the objects a robot link touches;
    ``touches[i]``: what else object i touches (other objects by index, ``None`` for anything
    else: the bins, the ground). Objects that touch each other form groups; a group is carried
    when one of its objects touches the robot and none touches anything but the robot and the
    group (an object hanging on another that the fingers hold is carried too; one the fingers
    brush as it lies in the pile is not)."""
    on_robot = {int(i) for i in on_robot}
    carried: set[int] = set()
    seen: set[int] = set()
    for start in on_robot:
        if start in seen:
            continue
        group, frontier, grounded = set(), [start], False
        while frontier:
            i = frontier.pop()
            if i in group:
                continue
            group.add(i)
            for other in touches.get(i, ()):
                if other is None:
                    grounded = True
                else:
                    frontier.append(int(other))
        seen |= group
        if not grounded:
            carried |= group
    return frozenset(carried)


def classify_fates(positions: np.ndarray, on_robot, pick_bin: BinFootprint, drop_bin: BinFootprint,
                   park_x_m: float, floor_z_m: float = 0.1) -> list[Fate]:
    """Each object's :class:`Fate` from its centre (``positions`` (N, 3)) and the indices of the
    objects a robot link touches (``on_robot``). Checked in this order: parked beyond
    ``park_x_m`` (removed), on the robot, delivered, in the pick bin, over either bin's walls, on
    the floor (centre below ``floor_z_m``: a resting object of this world's sizes), elsewhere (in
    the air, or on something the task does not know)."""
    p = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    touching = set(int(i) for i in on_robot)
    in_pick, in_drop = pick_bin.holds(p), drop_bin.holds(p)
    on_pick_wall, on_drop_wall = pick_bin.over_walls(p), drop_bin.over_walls(p)
    fates = []
    for i, (x, _, z) in enumerate(p):
        if x > park_x_m:
            fate = Fate.REMOVED
        elif i in touching:
            fate = Fate.ON_ROBOT
        elif in_drop[i]:
            fate = Fate.DELIVERED
        elif in_pick[i]:
            fate = Fate.IN_BIN
        elif on_pick_wall[i]:
            fate = Fate.PICK_BIN_WALL
        elif on_drop_wall[i]:
            fate = Fate.DROP_BIN_WALL
        elif z < floor_z_m:
            fate = Fate.FLOOR
        else:
            fate = Fate.ELSEWHERE
        fates.append(fate)
    return fates


def fate_counts(fates: dict[str, str]) -> dict[str, int]:
    """How many objects have each fate of :data:`PILE_FATES` (zeros included), from a name -> fate map."""
    values = list(fates.values())
    unknown = sorted(set(values) - set(PILE_FATES))
    if unknown:
        raise ValueError(f"fates must be among {PILE_FATES}, got {unknown}")
    return {f: values.count(f) for f in PILE_FATES}


def fate_changes(before: dict[str, str], after: dict[str, str]) -> tuple[list[str], dict[str, str]]:
    """What one attempt did to the pile: the objects newly delivered, and the objects that were in a
    bin before and are out of both after (name -> where they are now)."""
    delivered = [n for n, f in after.items() if f == Fate.DELIVERED and before.get(n) != Fate.DELIVERED]
    bins = (Fate.IN_BIN, Fate.DELIVERED)
    escaped = {n: str(f) for n, f in after.items() if f not in bins and before.get(n) in bins}
    return delivered, escaped


def fate_moves(before: dict[str, str], after: dict[str, str]) -> dict[str, tuple[str, str]]:
    """Every object whose fate one attempt changed: name -> (fate before, fate after). Unlike
    ``fate_changes`` it holds the moves between two places out of the bins too (an object that
    hung on the robot falling to the floor), so a pile's records trace every object to its end."""
    return {n: (str(before[n]), str(f)) for n, f in after.items() if n in before and before[n] != f}


class Lie(StrEnum):
    """How an object left in the pick bin lies, the first that applies in this order."""

    #: within ``wall_gap_m`` of two walls
    CORNER = "corner"
    #: within ``wall_gap_m`` of one wall
    WALL = "wall"
    #: another object rests on it
    UNDER = "under"
    #: its lowest point is off the floor: it rests or leans on another object
    ON_ANOTHER = "on_another"
    #: lower than ``flat_height_m`` (a top-down grasp has little to close on)
    FLAT = "flat"
    FREE = "free"


LIES = tuple(lie.value for lie in Lie)


def classify_lie(lo: np.ndarray, hi: np.ndarray, pick_bin: BinFootprint, beneath_another: bool,
                 wall_gap_m: float = 0.01, flat_height_m: float = 0.02, floor_gap_m: float = 0.005) -> Lie:
    """How an object whose world bounding box is ``lo``..``hi`` (3,) lies in ``pick_bin``
    (:class:`Lie`); ``beneath_another``: another object rests on it."""
    half, center = pick_bin.inner_m / 2, np.asarray(pick_bin.center_xy, dtype=np.float64)
    walls = sum(bool(lo[a] - (center[a] - half) < wall_gap_m or (center[a] + half) - hi[a] < wall_gap_m)
                for a in (0, 1))
    if walls == 2:
        return Lie.CORNER
    if walls == 1:
        return Lie.WALL
    if beneath_another:
        return Lie.UNDER
    if lo[2] > floor_gap_m:
        return Lie.ON_ANOTHER
    if hi[2] - lo[2] < flat_height_m:
        return Lie.FLAT
    return Lie.FREE


def object_kind(name: str) -> str:
    """An object's kind from its name in the task (``obj02_household_cylinder_010`` -> ``cylinder``):
    without the slot prefix, the category and the trailing number."""
    kind = re.sub(r"^obj\d+_", "", name)
    kind = re.sub(r"^(adversarial|household)_", "", kind)
    return re.sub(r"_\d+$", "", kind) or name
