"""The simulator's ground truth about the pile in the bin: its grasps and what lies where.

``SceneGroundTruth(env)`` reads the objects' poses and convex parts from a ClutterBin-v1 env
and computes, once per state of the pile, the antipodal grasps the hand can execute that
``perception.train.labels.label_pile`` draws training labels from (the same rules: friction cone,
opening, and the pick loop's own clearance test, ``datatypes.ExecutionRule``, with the pick
loop's settings). The perfect-perception detector
(``perception.oracle``) and the per-attempt judge of the pick loop both read it. The pile is
the objects in play that the robot does not carry (``objects_carried_by_robot``: an object
hanging on the fingers is no grasp of the pile, and it moves with every step of the hand). The
pile's state is those objects' poses: any of them that moved more than ``move_tolerance_m``
(or turned noticeably) since the last computation makes the next query recompute.
"""

from __future__ import annotations

import numpy as np

from mvp_tasks.datatypes import ExecutionRule
from mvp_tasks.perception.train.labels import LabelConfig, WorldGrasps, label_pile
from mvp_tasks.perception.train.solids import BinSpec, Solid, make_solid, part_heights, pose_matrix

#: Objects parked off-stage by the task (removed from play) have x beyond this.
_PARKED_X_M = 2.0
#: Below this height above the floor a surface is the floor itself.
_FLOOR_M = 0.002


class SceneGroundTruth:
    """Ground-truth grasps (``grasps()``) and surface owner (``object_under(xy)``) of ``env``'s pile.

    ``object_index`` of the grasps indexes ``env.objects``. ``seed``: the label sampling's
    stream, combined with the pile's seed and the number of recomputations, so the same pile
    and history give the same grasps. ``rule``: when the hand can execute a grasp (default:
    the configs' defaults; the experiment app passes the arm's, :meth:`use_rule`).
    """

    def __init__(self, env, config: LabelConfig | None = None, seed: int = 0,
                 move_tolerance_m: float = 0.002, rule: ExecutionRule | None = None) -> None:
        self.config = config or LabelConfig()
        self.rule = rule or ExecutionRule()
        self.seed = int(seed)
        self.move_tolerance_m = float(move_tolerance_m)
        self.recomputations = 0
        self._env = None
        self._state = None
        if env is not None:
            self.attach(env)

    def attach(self, env) -> None:
        self._env = env.unwrapped
        self._state = None

    def use_rule(self, rule: ExecutionRule) -> None:
        """Judge executability by ``rule`` from now on (the grasps are recomputed)."""
        self.rule = rule
        self._state = None

    @property
    def env(self):
        """The (unwrapped) env it reads."""
        if self._env is None:
            raise RuntimeError("SceneGroundTruth has no env: pass env= or call attach(env)")
        return self._env

    @property
    def bin_spec(self) -> BinSpec:
        env = self._env
        return BinSpec(inner_m=env.BIN_INNER_M, wall_height_m=env.BIN_WALL_HEIGHT_M)

    def _poses(self) -> np.ndarray:
        return self._env.object_poses().astype(np.float64)

    def _current(self) -> dict:
        if self._env is None:
            raise RuntimeError("SceneGroundTruth has no env: pass env= or call attach(env)")
        poses = self._poses()
        seed = int(self._env._episode_seed[0])
        carried = self._env.objects_carried_by_robot()
        keep = np.array([i for i in np.flatnonzero(poses[:, 0] < _PARKED_X_M) if i not in carried], dtype=np.int64)
        state = self._state
        if (state is not None and state["pile_seed"] == seed and state["poses"].shape == poses.shape
                and np.array_equal(state["keep"], keep)):
            moved = np.linalg.norm(poses[keep, :3] - state["poses"][keep, :3], axis=1)
            turned = 1.0 - np.abs(np.einsum("ij,ij->i", poses[keep, 3:], state["poses"][keep, 3:]))
            if np.all(moved <= self.move_tolerance_m) and np.all(turned <= 1e-4):
                return state
        self.recomputations += 1
        models = self._env.object_models
        solids = [make_solid(models[i].collision_parts, pose_matrix(poses[i])) for i in keep]
        self._state = {"pile_seed": seed, "poses": poses, "keep": keep, "solids": solids,
                       "n": self.recomputations, "grasps": None}
        return self._state

    def grasps(self) -> WorldGrasps:
        """Every ground-truth grasp of the pile as it lies now (``object_index`` into ``env.objects``)."""
        state = self._current()
        if state["grasps"] is None:
            keep = state["keep"]
            models = self._env.object_models
            rng = np.random.default_rng([self.seed, state["pile_seed"], state["n"]])
            found = label_pile([models[i].collision_parts for i in keep], state["poses"][keep], rng,
                               self.config, self.bin_spec, rule=self.rule)
            state["grasps"] = WorldGrasps(**{**found.__dict__, "object_index": keep[found.object_index]})
        return state["grasps"]

    def object_under(self, xy) -> int | None:
        """The object whose top surface is the highest over world ``xy`` (index into ``env.objects``),
        or None where the floor (or nothing in the bin) is."""
        return self.objects_under(np.asarray(xy, dtype=np.float64).reshape(1, 2))[0]

    def surface_heights(self, xy: np.ndarray) -> np.ndarray:
        """(K,) the pile's true top surface over points ``xy`` (K, 2): the highest object there, or
        the floor (0)."""
        top, _ = surface_owner(self._current()["solids"], np.asarray(xy, dtype=np.float64).reshape(-1, 2))
        return np.maximum(top, 0.0)

    def objects_under(self, xy: np.ndarray) -> list[int | None]:
        """:meth:`object_under` at each of the points ``xy`` (K, 2)."""
        state = self._current()
        top, owner = surface_owner(state["solids"], np.asarray(xy, dtype=np.float64).reshape(-1, 2))
        return [None if o < 0 or t < _FLOOR_M else int(state["keep"][o]) for t, o in zip(top, owner)]


def surface_owner(solids: list[Solid], xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(top height (K,), index of the solid that is the top (K,), -1 for none) over points ``xy`` (K, 2)."""
    top = np.full(len(xy), -np.inf)
    owner = np.full(len(xy), -1, np.int64)
    for k, solid in enumerate(solids):
        inside = np.all((xy >= solid.part_bounds[:, 0, None, :2]) & (xy <= solid.part_bounds[:, 1, None, :2]),
                        axis=2)  # (P, K)
        for p in np.flatnonzero(inside.any(axis=1)):
            h = part_heights(solid.normals[p], solid.offsets[p], xy)
            higher = h > top
            top = np.where(higher, h, top)
            owner = np.where(higher, k, owner)
    return top, owner
