"""How ClutterBin-v1 drops and settles its pile, deterministically from the reset seed."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from mvp_tasks.objects.model import ObjectModel

log = logging.getLogger(__name__)


@dataclass
class PileReport:
    """What happened while a pile settled."""

    seed: int
    names: list[str]
    settle_steps: int = 0
    respawned: list[str] = field(default_factory=list)
    removed: list[str] = field(default_factory=list)


class PileSettling:
    """The pile's drop and settle, a mixin of :class:`~mvp_tasks.tasks.clutter_bin.ClutterBinEnv`:
    objects are dropped in waves of ``wave_size`` on a 2 x 2 grid of slots, settled until still,
    and any that left the bin are dropped again over the emptiest part of the pile, up to
    ``max_respawns`` times, then parked off-stage. Uses the env's ``objects``,
    ``object_models``, ``_set_pose``, ``_positions``, ``_step_physics``, ``_in_bin_mask`` and
    ``_park_xyz``."""

    SETTLE_TOLERANCE_M = 0.002
    MAX_SETTLE_STEPS = 400
    WAVE_STEPS = 25

    def _drop_pose(self, rng, model: ObjectModel, slot: int) -> tuple[list[float], list[float]]:
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        radius = float(np.linalg.norm(model.extents_m) / 2)
        # slots on a 2 x 2 grid so that one wave never starts interpenetrating
        offset = 0.065 * np.array([(-1) ** (slot % 2), (-1) ** (slot // 2 % 2)])
        xy = offset + rng.uniform(-0.02, 0.02, size=2)
        return [float(xy[0]), float(xy[1]), self.BIN_WALL_HEIGHT_M + 0.04 + radius + 0.1 * (slot // 4)], list(q)

    def _settle_pile(self, rng: np.random.Generator) -> None:
        """Drop the objects in waves, settle, respawn or remove any that left the bin."""
        report = PileReport(seed=int(self._episode_seed[0]), names=[m.name for m in self.object_models])
        for i, actor in enumerate(self.objects):
            self._set_pose(actor, self._park_xyz(i), [1, 0, 0, 0])
        order = rng.permutation(len(self.objects))
        for start in range(0, len(order), self.wave_size):
            for slot, i in enumerate(order[start:start + self.wave_size]):
                self._set_pose(self.objects[i], *self._drop_pose(rng, self.object_models[i], slot))
            self._step_physics(self.WAVE_STEPS)
            report.settle_steps += self.WAVE_STEPS
        report.settle_steps += self._settle_until_still()
        respawns = np.zeros(len(self.objects), int)
        while True:
            positions = self._positions()  # one pose query per object, not one per object pair
            parked = positions[:, 0] > self.PARK_XYZ[0] - 0.5
            outside = [int(i) for i in np.flatnonzero(~self._in_bin_mask(positions=positions) & ~parked)]
            if not outside:
                break
            for slot, i in enumerate(outside):
                name = self.object_models[i].name
                if respawns[i] < self.max_respawns:
                    respawns[i] += 1
                    report.respawned.append(name)
                    xyz, q = self._drop_pose(rng, self.object_models[i], slot)
                    xyz[:2] = self._emptiest_xy(positions[~parked & (np.arange(len(positions)) != i)])
                    xyz[2] = max(xyz[2], float(positions[~parked, 2].max(initial=0.0))
                                 + float(np.linalg.norm(self.object_models[i].extents_m)) / 2 + 0.03)
                    self._set_pose(self.objects[i], xyz, q)
                    positions[i] = xyz  # the next respawn of this round avoids it
                else:
                    report.removed.append(name)
                    self._set_pose(self.objects[i], self._park_xyz(i), [1, 0, 0, 0])
            report.settle_steps += self._settle_until_still()
        if report.respawned or report.removed:
            log.info("pile %d: respawned %s, removed %s", report.seed, report.respawned, report.removed)
        self.pile_report = report

    def _emptiest_xy(self, others: np.ndarray) -> list[float]:
        """The point of a 7 x 7 grid over the bin's middle farthest from every other object's centre:
        where an object that left the bin is dropped again (the first of equals)."""
        axis = np.linspace(-0.3, 0.3, 7) * self.BIN_INNER_M
        grid = np.stack(np.meshgrid(axis, axis, indexing="ij"), -1).reshape(-1, 2)
        if len(others) == 0:
            return [0.0, 0.0]
        clearance = np.min(np.linalg.norm(grid[:, None] - others[None, :, :2], axis=2), axis=1)
        return [float(v) for v in grid[int(np.argmax(clearance))]]

    def _settle_until_still(self) -> int:
        """Step until no object moves more than SETTLE_TOLERANCE_M in 0.1 s, or the step cap."""
        steps, before = 0, self._positions()
        while steps < self.MAX_SETTLE_STEPS:
            self._step_physics(10)
            steps += 10
            after = self._positions()
            if len(after) == 0 or np.max(np.linalg.norm(after - before, axis=1)) < self.SETTLE_TOLERANCE_M:
                break
            before = after
        return steps
