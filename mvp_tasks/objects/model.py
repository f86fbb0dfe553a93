"""An object the bin can hold: a visual mesh and its exact or approximate convex parts."""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

CATEGORIES = ("adversarial", "household")
#: How an object's surface looks to the camera (visual only; physics ignores it): ``matte`` (the
#: depth camera sees it as it is), ``black`` (absorbs the D435's infrared pattern), ``transparent``
#: (the pattern passes through it) and ``specular`` (mirrors the pattern near the mirror angle).
#: ``sensors.materials`` models what each does to a D435's depth.
MATERIALS = ("matte", "black", "transparent", "specular")


def default_cache_dir() -> Path:
    """The on-disk cache: ``$MVP_TASKS_CACHE`` or ``~/.cache/mvp_tasks``."""
    return Path(os.environ.get("MVP_TASKS_CACHE", Path.home() / ".cache" / "mvp_tasks"))


@dataclass(frozen=True)
class ObjectModel:
    """One rigid object, in its own frame with the origin at its centroid.

    ``collision_parts`` are convex meshes whose union is the collision shape (exact for
    the procedural generators, CoACD hulls for mesh folders); ``visual`` is what the
    camera sees; ``material`` (:data:`MATERIALS`) how its surface looks to the camera.
    """

    name: str
    category: str
    visual: trimesh.Trimesh
    collision_parts: tuple[trimesh.Trimesh, ...]
    density_kg_m3: float = 500.0
    color_rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)
    material: str = "matte"
    _files: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.category not in CATEGORIES:
            raise ValueError(f"ObjectModel.category must be one of {CATEGORIES}, got {self.category!r}")
        if not self.collision_parts:
            raise ValueError(f"ObjectModel {self.name!r}: no collision parts")
        if self.material not in MATERIALS:
            raise ValueError(f"ObjectModel {self.name!r}: material must be one of {MATERIALS}, got {self.material!r}")
        if not (np.isfinite(self.density_kg_m3) and self.density_kg_m3 > 0):
            raise ValueError(f"ObjectModel {self.name!r}: density_kg_m3 must be > 0, got {self.density_kg_m3}")

    @property
    def extents_m(self) -> np.ndarray:
        """Axis-aligned bounding-box size of the visual mesh, metres."""
        return self.visual.extents

    def content_hash(self) -> str:
        """A digest of the geometry, used to name the files the simulator loads."""
        h = hashlib.sha256()
        for mesh in (self.visual, *self.collision_parts):
            h.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
            h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
        return h.hexdigest()[:20]

    def files(self, cache_dir: Path | None = None) -> tuple[Path, list[Path]]:
        """Write (once) the visual and each convex part as .obj; return their paths."""
        if "paths" in self._files:
            return self._files["paths"]
        folder = Path(cache_dir or default_cache_dir()) / "meshes" / self.content_hash()
        visual_path = folder / "visual.obj"
        part_paths = [folder / f"part_{i:03d}.obj" for i in range(len(self.collision_parts))]
        if not all(p.exists() for p in (visual_path, *part_paths)):
            folder.mkdir(parents=True, exist_ok=True)
            for mesh, path in zip((self.visual, *self.collision_parts), (visual_path, *part_paths)):
                tmp = path.with_suffix(f".tmp{os.getpid()}.obj")
                mesh.export(tmp)
                tmp.replace(path)  # atomic: a crash never leaves half a file behind
        self._files["paths"] = (visual_path, part_paths)
        return visual_path, part_paths


def assemble(name: str, category: str, parts: list[trimesh.Trimesh], **kwargs) -> ObjectModel:
    """An object from convex parts: the visual is their union, re-centred at the centroid."""
    parts = [p.convex_hull for p in parts]
    volumes = np.array([p.volume for p in parts])
    centroid = (np.array([p.center_mass for p in parts]) * volumes[:, None]).sum(0) / volumes.sum()
    shifted = []
    for p in parts:
        q = p.copy()
        q.apply_translation(-centroid)
        shifted.append(q)
    visual = trimesh.util.concatenate(shifted)
    return ObjectModel(name=name, category=category, visual=visual, collision_parts=tuple(shifted), **kwargs)
