"""Seeded procedural objects: household primitives and Dex-Net-style adversarial shapes.

Every shape is built from convex parts that the generator knows exactly, so no convex
decomposition is needed. Each object fits the Panda's 8 cm opening along some axis.

Household (Morrison et al. 2019, Sec. V: everyday objects): boxes, cylinders, spheres,
capsules, ellipsoids, mugs and bowls. Adversarial (in the spirit of Dex-Net 2.0's
adversarial set, Mahler et al. 2017): compounds of primitives at odd angles, concave
extrusions (L, T, U, crosses, stars), rings and handles, blocks with holes, zig-zags.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from mvp_tasks.objects.model import CATEGORIES, ObjectModel, assemble
from mvp_tasks.validation import check_fraction, check_int

# ----------------------------------------------------------------------------- parts


def _box(extents, pose: np.ndarray | None = None) -> trimesh.Trimesh:
    return trimesh.creation.box(extents=extents, transform=pose)


def _cylinder(radius: float, height: float, pose: np.ndarray | None = None, sections: int = 20):
    return trimesh.creation.cylinder(radius=radius, height=height, sections=sections, transform=pose)


def _pose(rotation: Rotation | None = None, translation=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    if rotation is not None:
        T[:3, :3] = rotation.as_matrix()
    T[:3, 3] = translation
    return T


def _hull(points: np.ndarray) -> trimesh.Trimesh:
    return trimesh.Trimesh(vertices=points).convex_hull


def _ring_segments(r_in: float, r_out: float, height: float, n: int, z0: float = 0.0,
                   arc_rad: float = 2 * np.pi, start_rad: float = 0.0) -> list[trimesh.Trimesh]:
    """A (partial) annulus of ``n`` convex wedge segments about z, between z0 and z0 + height."""
    parts = []
    edges = start_rad + np.linspace(0.0, arc_rad, n + 1)
    for a0, a1 in zip(edges[:-1], edges[1:]):
        ang = np.array([a0, a1])
        ring = [np.stack([r * np.cos(ang), r * np.sin(ang)], 1) for r in (r_in, r_out)]
        xy = np.concatenate(ring)
        pts = np.concatenate([np.c_[xy, np.full(4, z0)], np.c_[xy, np.full(4, z0 + height)]])
        parts.append(_hull(pts))
    return parts


def _prism(polygon_xy: np.ndarray, thickness: float) -> trimesh.Trimesh:
    """A convex polygon extruded along z, centred on z = 0."""
    lo = np.c_[polygon_xy, np.full(len(polygon_xy), -thickness / 2)]
    hi = np.c_[polygon_xy, np.full(len(polygon_xy), thickness / 2)]
    return _hull(np.concatenate([lo, hi]))


# ----------------------------------------------------------------------------- household


def _household_box(rng):
    return [_box([rng.uniform(0.02, 0.065), rng.uniform(0.03, 0.10), rng.uniform(0.02, 0.08)])]


def _household_cylinder(rng):
    return [_cylinder(rng.uniform(0.015, 0.035), rng.uniform(0.03, 0.11))]


def _household_sphere(rng):
    return [trimesh.creation.icosphere(subdivisions=2, radius=rng.uniform(0.02, 0.035))]


def _household_capsule(rng):
    return [trimesh.creation.capsule(height=rng.uniform(0.02, 0.07), radius=rng.uniform(0.012, 0.028),
                                     count=[12, 12])]


def _household_ellipsoid(rng):
    s = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    s.apply_scale([rng.uniform(0.018, 0.035), rng.uniform(0.025, 0.05), rng.uniform(0.015, 0.03)])
    return [s]


def _household_mug(rng):
    r_out, height, wall = rng.uniform(0.028, 0.038), rng.uniform(0.06, 0.10), 0.005
    parts = _ring_segments(r_out - wall, r_out, height, n=10, z0=-height / 2)
    parts.append(_cylinder(r_out, wall, _pose(translation=(0, 0, -height / 2 + wall / 2)), sections=10))
    # a handle: three bars on the +x side
    reach, hz = rng.uniform(0.018, 0.028), height * rng.uniform(0.5, 0.7)
    t = 0.007
    parts.append(_box([reach, t, t], _pose(translation=(r_out + reach / 2 - 0.002, 0, hz / 2))))
    parts.append(_box([reach, t, t], _pose(translation=(r_out + reach / 2 - 0.002, 0, -hz / 2))))
    parts.append(_box([t, t, hz + t], _pose(translation=(r_out + reach - 0.002, 0, 0))))
    return parts


def _household_bowl(rng):
    radius, wall, n_sectors, n_rings = rng.uniform(0.045, 0.065), 0.005, 8, 3
    parts = []
    # a spherical cap shell from the rim (polar angle pi/2) down to ~ 25 deg from the pole
    polar = np.linspace(np.pi / 2, np.deg2rad(25), n_rings + 1)
    azim = np.linspace(0.0, 2 * np.pi, n_sectors + 1)
    for p0, p1 in zip(polar[:-1], polar[1:]):
        for a0, a1 in zip(azim[:-1], azim[1:]):
            pts = []
            for r in (radius - wall, radius):
                for p in (p0, p1):
                    for a in (a0, a1):
                        pts.append([r * np.sin(p) * np.cos(a), r * np.sin(p) * np.sin(a), -r * np.cos(p)])
            parts.append(_hull(np.array(pts)))
    base_r = radius * np.sin(np.deg2rad(25))
    parts.append(_cylinder(base_r + 0.002, wall, _pose(translation=(0, 0, -radius * np.cos(np.deg2rad(25)))), 10))
    return parts


# ----------------------------------------------------------------------------- adversarial


def _adversarial_compound(rng):
    """3-5 bars and rods joined end to end at odd angles."""
    parts, anchor = [], np.zeros(3)
    for _ in range(rng.integers(3, 6)):
        rot = Rotation.from_rotvec(rng.normal(size=3) * rng.uniform(0.6, 1.5))
        length = rng.uniform(0.03, 0.06)
        if rng.random() < 0.5:
            part = _box([rng.uniform(0.012, 0.025), rng.uniform(0.012, 0.025), length])
        else:
            part = _cylinder(rng.uniform(0.006, 0.012), length, sections=12)
        axis = rot.apply([0.0, 0.0, length / 2])
        part.apply_transform(_pose(rot, anchor + axis))
        parts.append(part)
        anchor = anchor + 2 * axis * rng.uniform(0.7, 1.0)
    return parts


def _adversarial_extrusion(rng):
    """A concave letter or star, extruded: L, T, U, a cross or a 5-point star."""
    kind = rng.choice(["L", "T", "U", "cross", "star"])
    t, a, b = rng.uniform(0.012, 0.022), rng.uniform(0.05, 0.08), rng.uniform(0.04, 0.07)
    thickness = rng.uniform(0.015, 0.035)

    def rect(x0, y0, x1, y1):
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])

    if kind == "L":
        polys = [rect(0, 0, a, t), rect(0, t, t, b)]
    elif kind == "T":
        polys = [rect(-a / 2, b - t, a / 2, b), rect(-t / 2, 0, t / 2, b - t)]
    elif kind == "U":
        polys = [rect(0, 0, a, t), rect(0, t, t, b), rect(a - t, t, a, b)]
    elif kind == "cross":
        polys = [rect(-a / 2, -t / 2, a / 2, t / 2), rect(-t / 2, -b / 2, -t / 2 + t, -t / 2),
                 rect(-t / 2, t / 2, t / 2, b / 2)]
    else:
        r_out, r_in = a / 2, a / 2 * rng.uniform(0.3, 0.45)
        ang = np.pi / 2 + np.arange(10) * np.pi / 5
        r = np.where(np.arange(10) % 2 == 0, r_out, r_in)
        star = np.stack([r * np.cos(ang), r * np.sin(ang)], 1)
        polys = [np.array([[0.0, 0.0], star[i - 1], star[i], star[(i + 1) % 10]]) for i in range(0, 10, 2)]
    return [_prism(p, thickness) for p in polys]


def _adversarial_ring(rng):
    """A ring, optionally a handle standing on a block."""
    r_out = rng.uniform(0.025, 0.04)
    r_in = r_out - rng.uniform(0.008, 0.014)
    height = rng.uniform(0.01, 0.025)
    if rng.random() < 0.5:
        return _ring_segments(r_in, r_out, height, n=10)
    # half ring standing on a block: a handle
    arc = _ring_segments(r_in, r_out, height, n=6, arc_rad=np.pi)
    stand = Rotation.from_euler("x", 90, degrees=True)
    for p in arc:
        p.apply_transform(_pose(stand))
    block = _box([2 * r_out + 0.01, rng.uniform(0.03, 0.05), rng.uniform(0.012, 0.02)])
    block.apply_translation([0, 0, -block.extents[2] / 2])
    return [*arc, block]


def _adversarial_holed_block(rng):
    """A block with a rectangular hole through it: four bars around the hole."""
    outer = np.array([rng.uniform(0.05, 0.08), rng.uniform(0.05, 0.08)])
    hole = outer * rng.uniform(0.4, 0.65, size=2)
    depth = rng.uniform(0.015, 0.04)
    side = (outer - hole) / 2
    return [
        _box([outer[0], side[1], depth], _pose(translation=(0, (hole[1] + side[1]) / 2, 0))),
        _box([outer[0], side[1], depth], _pose(translation=(0, -(hole[1] + side[1]) / 2, 0))),
        _box([side[0], hole[1], depth], _pose(translation=((hole[0] + side[0]) / 2, 0, 0))),
        _box([side[0], hole[1], depth], _pose(translation=(-(hole[0] + side[0]) / 2, 0, 0))),
    ]


def _adversarial_zigzag(rng):
    """Thin plates joined at alternating angles, like a folded strip."""
    n, length, width, t = rng.integers(3, 5), rng.uniform(0.025, 0.04), rng.uniform(0.02, 0.04), 0.008
    bend = rng.uniform(0.6, 1.2)
    parts, point, heading = [], np.zeros(3), 0.0
    for i in range(n):
        heading = bend if i % 2 == 0 else -bend
        direction = np.array([np.cos(heading), 0.0, np.sin(heading)])
        rot = Rotation.from_euler("y", -heading)
        parts.append(_box([length + t, width, t], _pose(rot, point + direction * length / 2)))
        point = point + direction * length
    return parts


HOUSEHOLD_SHAPES = {
    "box": _household_box, "cylinder": _household_cylinder, "sphere": _household_sphere,
    "capsule": _household_capsule, "ellipsoid": _household_ellipsoid, "mug": _household_mug,
    "bowl": _household_bowl,
}
ADVERSARIAL_SHAPES = {
    "compound": _adversarial_compound, "extrusion": _adversarial_extrusion, "ring": _adversarial_ring,
    "holed_block": _adversarial_holed_block, "zigzag": _adversarial_zigzag,
}
_MAX_EXTENT_M = 0.12
_HOUSEHOLD_DENSITY = (300.0, 900.0)
_ADVERSARIAL_DENSITY = (400.0, 1000.0)


def make_object(category: str, index: int, library_seed: int = 0) -> ObjectModel:
    """Object ``index`` of a category's library: the same (category, index, seed) gives the same object."""
    if category not in CATEGORIES:
        raise ValueError(f"category must be one of {CATEGORIES}, got {category!r}")
    if index < 0:
        raise ValueError(f"index must be >= 0, got {index}")
    return _make_object_cached(category, int(index), int(library_seed))


@lru_cache(maxsize=512)
def _make_object_cached(category: str, index: int, library_seed: int) -> ObjectModel:
    rng = np.random.default_rng([library_seed, CATEGORIES.index(category), index])
    shapes = HOUSEHOLD_SHAPES if category == "household" else ADVERSARIAL_SHAPES
    names = sorted(shapes)
    kind = names[index % len(names)]  # cycle through the kinds so every library has them all
    parts = shapes[kind](rng)
    extent = np.ptp(np.concatenate([p.vertices for p in parts]), axis=0).max()
    if extent > _MAX_EXTENT_M:  # long chains: shrink so the pile stays a pile of hand-sized things
        for p in parts:
            p.apply_scale(_MAX_EXTENT_M / extent)
    lo, hi = _HOUSEHOLD_DENSITY if category == "household" else _ADVERSARIAL_DENSITY
    hue = rng.uniform(0.0, 1.0)
    color = tuple(float(c) for c in _hsv_to_rgb(hue, 0.55, 0.85)) + (1.0,)
    return assemble(f"{category}_{kind}_{index:03d}", category, parts,
                    density_kg_m3=float(rng.uniform(lo, hi)), color_rgba=color)


def _hsv_to_rgb(h: float, s: float, v: float) -> tuple[float, float, float]:
    i, f = int(h * 6) % 6, h * 6 - int(h * 6)
    p, q, t = v * (1 - s), v * (1 - f * s), v * (1 - (1 - f) * s)
    return [(v, t, p), (q, v, p), (p, v, t), (p, q, v), (t, p, v), (v, p, q)][i]


@dataclass
class ProceduralObjectSet:
    """A seeded library of ``library_size`` objects per category; piles draw from it.

    ``library_seed`` fixes the library (the objects themselves); the pile's seed picks which
    objects are used, so two piles with different seeds share a library but not a pile.
    ``black_share``, ``transparent_share`` and ``specular_share``: the shares of the household
    library made of each challenging material (``model.MATERIALS``; visual only), the objects
    chosen by a permutation seeded from ``library_seed``; the rest, and every adversarial
    (3D-printed) object, are matte. All 0: every object matte.
    """

    library_size: int = 40
    library_seed: int = 0
    black_share: float = 0.1
    transparent_share: float = 0.1
    specular_share: float = 0.0

    def __post_init__(self) -> None:
        self.library_size = check_int("objects.library_size", self.library_size, 1)
        self.library_seed = check_int("objects.library_seed", self.library_seed, 0)
        shares = {m: check_fraction(f"objects.{m}_share", getattr(self, f"{m}_share"), low_open=False)
                  for m in ("black", "transparent", "specular")}
        if sum(shares.values()) > 1.0:
            raise ValueError(f"objects.black_share + transparent_share + specular_share must be <= 1, got {shares}")
        order = np.random.default_rng([self.library_seed, 99]).permutation(self.library_size)
        self._household_material = np.full(self.library_size, "matte", dtype=object)
        start = 0
        for material, share in shares.items():
            count = int(round(share * self.library_size))
            self._household_material[order[start:start + count]] = material
            start += count

    def material_of(self, category: str, index: int) -> str:
        """The material of object ``index`` of a category's library."""
        return "matte" if category == "adversarial" else str(self._household_material[index])

    def sample(self, rng: np.random.Generator, num_adversarial: int, num_household: int) -> list[ObjectModel]:
        """Draw a pile's objects (without replacement while the library lasts)."""
        picks = []
        for category, n in (("adversarial", num_adversarial), ("household", num_household)):
            idx = rng.choice(self.library_size, size=n, replace=n > self.library_size)
            for i in idx:
                model, material = make_object(category, int(i), self.library_seed), self.material_of(category, int(i))
                picks.append(model if material == model.material else replace(model, material=material))
        return picks
