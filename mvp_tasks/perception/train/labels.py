"""Top-down antipodal grasp labels from object geometry, and their projection into images.

Labels for training GG-CNN (Morrison, Corke, Leitner, RSS 2018) on simulated piles. A
parallel-jaw gripper approaches straight down (world -z, the camera axis). Each object is a
union of convex parts (its ``collision_parts``, in world poses), which gives exact ray
casts and height maps through the parts' half-space form ``n . p <= d``. The algorithm:

1. sample surface points (area-weighted, seeded) with outward normals on the union's boundary;
2. cast up to two rays from each point into the object: along -normal where the normal is
   within ``max_axis_tilt_deg`` of horizontal, and horizontally (the fingers' closing
   direction, -normal projected) where it is tilted, within the friction cone; where each
   first leaves the union is an opposite contact. A pair is antipodal when both normals lie within the friction cone
   (``atan(mu)``) of the contact axis; the axis must be within ``max_axis_tilt_deg`` of
   horizontal and the opening ``width + 2 clearance`` must fit;
3. the grasp must be one the hand can execute, decided as the pick loop decides it
   (:func:`mvp_tasks.arm.clearance.grasp_heights`, one :class:`~mvp_tasks.datatypes.ExecutionRule`):
   the Panda hand's footprint (:data:`~mvp_tasks.arm.clearance.PANDA_HAND_FILE`), asked to the
   object's top at the grasp centre minus ``grasp_depth_m``, is raised over the scene's surface
   as the grid map holds it (the top surface, a 1 mm height map of all geometry, walls included,
   averaged over each ``clearance_cell_m`` cell) and must still reach ``min_grip_depth_m`` below
   that top (or the floor); the hand may press ``surface_give_m`` into the surface, or as far as
   the rule lets it if that is further (objects yield to it, walls and floor do not); nothing
   else may lie over the grasp centre; and the fingertips, at that height, must reach down to
   both contacts (the fingers close on the pair, not above it);
4. near-duplicates (same object, same ``dedup_cell_m`` cell, same ``dedup_angle_deg`` bin)
   keep the most antipodal pair.

Image labels (:func:`.projection.project_grasps`) follow GG-CNN's conventions, as in
:mod:`mvp_tasks.perception.train.targets`: pixel (row, col); the angle phi in [0, pi) is the
direction of the finger (closing) axis measured from +col towards -row (counter-clockwise as
the image is displayed), i.e. phi = atan2(-(row2 - row1), col2 - col1) for the projections
(row1, col1), (row2, col2) of the two fingers' sides; ``width_px`` is the opening and
``length_px`` the jaw size, both projected at the depth of the object's top at the grasp
centre, so that ``width_m = width_px * depth / f`` recovers the contact distance.

The geometry is :mod:`.solids`, the projection :mod:`.projection`. numpy + trimesh only (no
simulator).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import trimesh

from mvp_tasks.arm.clearance import HandShape, grasp_heights
from mvp_tasks.arm.tuning import WALL_MARGIN_M
from mvp_tasks.datatypes import ExecutionRule, GridSpec, HeightField
from mvp_tasks.perception.train.solids import (
    BinSpec,
    HeightMap,
    Solid,
    inside_any_part,
    make_solid,
    pose_matrix,
    ray_exit,
    scene_height_map,
)


@dataclass(frozen=True)
class LabelConfig:
    """Gripper and label parameters (SI units). Defaults: a Franka Panda hand, mu = 0.5. The fingers'
    widest opening is the execution rule's (``ExecutionRule.max_opening_m``): a contact pair is
    labelled up to that opening less ``finger_clearance_m`` a side."""

    finger_clearance_m: float = 0.004
    jaw_length_m: float = 0.02
    surface_give_m: float = 0.01
    friction_coefficient: float = 0.5
    max_axis_tilt_deg: float = 20.0
    min_width_m: float = 0.002
    sample_spacing_m: float = 0.003
    min_samples_per_object: int = 200
    max_samples_per_object: int = 4000
    height_map_cell_m: float = 0.001
    clearance_cell_m: float = 0.005
    dedup_cell_m: float = 0.004
    dedup_angle_deg: float = 15.0

    def __post_init__(self) -> None:
        for name in ("jaw_length_m", "friction_coefficient", "sample_spacing_m",
                     "height_map_cell_m", "clearance_cell_m",
                     "dedup_cell_m", "dedup_angle_deg"):
            if not getattr(self, name) > 0:
                raise ValueError(f"LabelConfig.{name} must be > 0, got {getattr(self, name)}")
        for name in ("finger_clearance_m", "surface_give_m", "min_width_m"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"LabelConfig.{name} must be >= 0, got {getattr(self, name)}")
        if not 0 <= self.max_axis_tilt_deg < 90:
            raise ValueError(f"LabelConfig.max_axis_tilt_deg must be in [0, 90), got "
                             f"{self.max_axis_tilt_deg}")
        ratio = self.clearance_cell_m / self.height_map_cell_m
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f"LabelConfig.clearance_cell_m must be a whole number of height_map_cell_m "
                             f"({self.height_map_cell_m}), got {self.clearance_cell_m}")
        if not 1 <= self.min_samples_per_object <= self.max_samples_per_object:
            raise ValueError("LabelConfig: need 1 <= min_samples_per_object <= max_samples_per_object, "
                             f"got {self.min_samples_per_object}, {self.max_samples_per_object}")

    @property
    def friction_cone_rad(self) -> float:
        return float(np.arctan(self.friction_coefficient))

    def max_width_m(self, rule: ExecutionRule) -> float:
        """The widest contact distance the fingers clear, opened as far as ``rule`` lets them."""
        return rule.max_opening_m - 2 * self.finger_clearance_m


@dataclass(frozen=True)
class WorldGrasps:
    """Top-down grasps in the world frame, M of them (struct of arrays).

    ``center_m`` (M, 3): the midpoint of the contacts; ``surface_z_m``: the object's top above
    that midpoint (what a camera overhead sees); ``angle_rad``: direction of the finger axis
    about world z from +x towards +y, in [0, pi); ``width_m``: horizontal distance between the
    contacts; ``jaw_length_m``; ``fingertip_z_m``; ``object_index``: into the solids given;
    ``contacts_m`` (M, 2, 3).
    """

    center_m: np.ndarray
    surface_z_m: np.ndarray
    angle_rad: np.ndarray
    width_m: np.ndarray
    jaw_length_m: np.ndarray
    fingertip_z_m: np.ndarray
    object_index: np.ndarray
    contacts_m: np.ndarray

    def __len__(self) -> int:
        return len(self.angle_rad)

    @property
    def surface_point_m(self) -> np.ndarray:
        """(M, 3): the grasp centre on the object's top surface."""
        return np.c_[self.center_m[:, :2], self.surface_z_m]

    def take(self, index: np.ndarray) -> WorldGrasps:
        return WorldGrasps(*(getattr(self, f)[index] for f in self.__dataclass_fields__))


# ----------------------------------------------------------------------------- geometry


def sample_surface(solid: Solid, rng: np.random.Generator, config: LabelConfig
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Area-weighted surface points and their outward normals, on the union's boundary."""
    tri = solid.triangles
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    count = int(np.clip(round(area.sum() / config.sample_spacing_m ** 2),
                        config.min_samples_per_object, config.max_samples_per_object))
    face = rng.choice(len(tri), size=count, p=area / area.sum())
    r1, r2 = np.sqrt(rng.random(count)), rng.random(count)
    w = np.stack([1 - r1, r1 * (1 - r2), r1 * r2], axis=1)
    points = np.einsum("ki,kij->kj", w, tri[face])
    normals = solid.triangle_normals[face]
    boundary = ~inside_any_part(solid, points + 5e-4 * normals)
    return points[boundary], normals[boundary]


# ----------------------------------------------------------------------------- labels


def _antipodal_pairs(solid: Solid, rng: np.random.Generator, config: LabelConfig, max_width_m: float) -> dict:
    """Candidate contact pairs on one solid that pass the antipodal, width (at most ``max_width_m``)
    and tilt tests. From each sampled point two rays go into the solid: along the inward normal,
    and horizontally, the way a top-down hand's fingers close (the pair at one height, which a
    curved side offers above its widest line, where the fingertips may reach it)."""
    tilt = np.deg2rad(config.max_axis_tilt_deg)
    cone = config.friction_cone_rad
    points, normals = sample_surface(solid, rng, config)
    # only rays that can pass: along the normal the axis is the normal, so it must be within the
    # tilt; across, the normal must be within the cone of the horizontal (and differ from it)
    nz = np.abs(normals[:, 2])
    along, tilted = nz <= np.sin(tilt) + 1e-9, (nz > 1e-6) & (nz <= np.sin(cone) + 1e-9)
    across = np.c_[-normals[tilted, :2], np.zeros(tilted.sum())]
    across /= np.linalg.norm(across, axis=1, keepdims=True)
    points, normals, directions = (np.r_[points[along], points[tilted]], np.r_[normals[along], normals[tilted]],
                                   np.r_[-normals[along], across])
    t, exit_normal = ray_exit(solid, points, directions)
    hit = np.isfinite(t)
    c1, n1, t, n2, axis = points[hit], normals[hit], t[hit], exit_normal[hit], directions[hit]
    c2 = c1 + t[:, None] * axis
    angle1 = np.arccos(np.clip(np.einsum("ij,ij->i", -n1, axis), -1, 1))
    angle2 = np.arccos(np.clip(np.einsum("ij,ij->i", n2, axis), -1, 1))
    width = np.linalg.norm((c2 - c1)[:, :2], axis=1)
    ok = ((angle1 <= cone) & (angle2 <= cone) & (np.abs(axis[:, 2]) <= np.sin(tilt))
          & (width >= config.min_width_m) & (width <= max_width_m))
    return {"c1": c1[ok], "c2": c2[ok], "score": np.maximum(angle1, angle2)[ok], "width": width[ok]}


def _best_per_bin(keys: np.ndarray, score: np.ndarray) -> np.ndarray:
    """Sorted indices of the lowest ``score`` among rows with equal integer ``keys`` (M, k)."""
    if len(score) == 0:
        return np.zeros(0, np.int64)
    order = np.lexsort((score, *keys.T[::-1]))
    sorted_keys = keys[order]
    first = np.ones(len(order), bool)
    first[1:] = np.any(sorted_keys[1:] != sorted_keys[:-1], axis=1)
    return np.sort(order[first])


def _bin_keys(object_index, centre_xy, angle, config: LabelConfig) -> np.ndarray:
    """Integer bins (object, x, y, angle) for removing near-duplicate grasps."""
    ix = np.floor(centre_xy / config.dedup_cell_m).astype(np.int64)
    ia = np.floor(angle / np.deg2rad(config.dedup_angle_deg)).astype(np.int64)
    return np.stack([object_index, ix[:, 0], ix[:, 1], ia], axis=1)


def label_pile(parts: Sequence[Sequence[trimesh.Trimesh]], poses: np.ndarray, rng: np.random.Generator,
               config: LabelConfig = LabelConfig(), bin_spec: BinSpec | None = None, hand: HandShape | None = None,
               rule: ExecutionRule | None = None) -> WorldGrasps:
    """Top-down antipodal grasps of a settled pile that ``hand`` (default: the Panda's) can execute by ``rule``
    (default: the pick loop's defaults).

    ``parts[i]``: object i's convex parts in its own frame; ``poses`` (N, 7) [x, y, z, qw, qx,
    qy, qz] in the world (z up, floor at 0, bin centred at the origin). Leave out objects that
    are not in the bin. ``object_index`` of the result indexes ``parts``; ``fingertip_z_m`` is
    where the fingertips go, at the height the grasp is executed.
    """
    bin_spec = BinSpec() if bin_spec is None else bin_spec
    hand = HandShape.load() if hand is None else hand
    rule = ExecutionRule() if rule is None else rule
    solids = [make_solid(p, pose_matrix(q)) for p, q in zip(parts, np.asarray(poses).reshape(-1, 7))]
    hmap = scene_height_map(solids, bin_spec, config.height_map_cell_m)
    found = []
    for k, solid in enumerate(solids):
        pair = _antipodal_pairs(solid, rng, config, config.max_width_m(rule))
        found.append({**pair, "object": np.full(len(pair["width"]), k, np.int64)})
    cat = {key: np.concatenate([f[key] for f in found]) if found else np.zeros(0) for key in
           ("c1", "c2", "score", "width", "object")}
    c1, c2 = cat["c1"].reshape(-1, 3), cat["c2"].reshape(-1, 3)
    obj = cat["object"].astype(np.int64)
    centre = (c1 + c2) / 2
    d = (c2 - c1)[:, :2]
    angle = np.mod(np.arctan2(d[:, 1], d[:, 0]), np.pi)
    i, j = hmap.cells(centre[:, :2])
    top, lowest_contact = hmap.top[i, j], np.minimum(c1[:, 2], c2[:, 2])
    cand = np.flatnonzero(hmap.owner[i, j] == obj)  # nothing else lies over the grasp centre
    # the fingertips go no lower than asked (a raise only lifts them): pairs below that they never reach
    cand = cand[lowest_contact[cand] >= top[cand] - rule.grasp_depth_m + hand.fingertip_dz - 1e-9]
    field = _height_field(hmap, bin_spec, config.clearance_cell_m)
    rule = replace(rule, surface_clearance_m=min(rule.surface_clearance_m, -config.surface_give_m))
    # every 8th footprint sample first: a grasp it already rules out, the whole hand rules out
    for shape in (hand.subsample(8), hand):
        heights = grasp_heights(shape, field, np.c_[centre[cand, :2], top[cand]], angle[cand],
                                cat["width"][cand], rule)
        cand, fingertip = cand[heights.executable], heights.tcp_z_m[heights.executable] + hand.fingertip_dz
    # the fingers close on the contacts only if they reach down to them, raised as they are (a pair
    # below the fingertips, e.g. a lying cylinder's equator, is not what they squeeze); the clearance
    # keeps the palm above them
    reached = lowest_contact[cand] >= fingertip
    cand, fingertip = cand[reached], fingertip[reached]
    best = _best_per_bin(_bin_keys(obj[cand], centre[cand, :2], angle[cand], config), cat["score"][cand])
    keep = cand[best]
    return WorldGrasps(center_m=centre[keep], surface_z_m=top[keep], angle_rad=angle[keep],
                       width_m=cat["width"][keep], jaw_length_m=np.full(len(keep), config.jaw_length_m),
                       fingertip_z_m=fingertip[best], object_index=obj[keep],
                       contacts_m=np.stack([c1[keep], c2[keep]], axis=1))


def _height_field(hmap: HeightMap, bin_spec: BinSpec, cell_m: float) -> HeightField:
    """The scene as the hand's clearance reads it: the bin's walls with the pick loop's margin, and
    the height map's top surface averaged over ``cell_m`` cells (as the grid map averages what the
    camera sees of it)."""
    k = int(round(cell_m / hmap.cell_m))
    n = hmap.top.shape[0] // k
    top = hmap.top[: n * k, : n * k].reshape(n, k, n, k).mean(axis=(1, 3))
    grid = GridSpec(center_xy=(hmap.x0 + n * cell_m / 2, hmap.y0 + n * cell_m / 2), size_m=n * cell_m,
                    cell_size_m=cell_m)
    return HeightField(bin_spec.inner_m / 2, bin_spec.wall_height_m, WALL_MARGIN_M, (0.0, 0.0), top.T, grid)


# ----------------------------------------------------------------------------- images


