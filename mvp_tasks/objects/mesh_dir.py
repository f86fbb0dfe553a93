"""Object sets read from folders of meshes (.obj, .stl, .ply), assumed in metres."""

from __future__ import annotations

import json
import logging
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from mvp_tasks.objects.decomposition import (
    DecompositionError,
    DecompositionParams,
    convex_decomposition,
    is_prepared,
)
from mvp_tasks.objects.model import MATERIALS, ObjectModel, default_cache_dir
from mvp_tasks.validation import check_choice, check_positive

log = logging.getLogger(__name__)

MESH_SUFFIXES = (".obj", ".stl", ".ply")
ON_BAD_MESH = ("error", "skip")


class BadMeshError(ValueError):
    """A mesh file that cannot be used: unreadable, empty or non-finite."""


def load_mesh(path: Path, scale: float = 1.0) -> trimesh.Trimesh:
    """Read one mesh file (scenes are flattened), scaled, centred on its centroid."""
    try:
        loaded = trimesh.load(path, force="mesh", process=True)
    except Exception as exc:  # trimesh raises many types for bad files
        raise BadMeshError(f"{path}: unreadable mesh ({type(exc).__name__}: {exc})") from exc
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0 or len(loaded.vertices) < 4:
        raise BadMeshError(f"{path}: empty mesh (no faces)")
    if not np.all(np.isfinite(loaded.vertices)):
        raise BadMeshError(f"{path}: mesh has non-finite vertices")
    mesh = loaded.copy()
    mesh.apply_scale(scale)
    if np.max(mesh.extents) <= 1e-4:
        raise BadMeshError(f"{path}: degenerate mesh (extent {np.max(mesh.extents):.2e} m after scale {scale})")
    thickness = float(np.min(trimesh.bounds.oriented_bounds(mesh)[1]))
    if thickness <= 1e-4:
        raise BadMeshError(f"{path}: degenerate mesh (flat: {thickness:.2e} m thick after scale {scale})")
    centre = mesh.center_mass if mesh.is_watertight and mesh.volume > 0 else mesh.bounds.mean(0)
    mesh.apply_translation(-centre)
    return mesh


@dataclass
class MeshDirObjectSet:
    """Objects from two folders, one per category. Non-convex meshes go through CoACD (cached).

    Every mesh is read when a category is first sampled (cheap); only the meshes a pile samples
    are decomposed, the first time they are (``scripts/prepare_objects.py folders=[DIR]`` fills the cache
    ahead, in parallel). ``on_bad_mesh``: a mesh that cannot be read, is empty or degenerate, or
    that CoACD decomposes into slivers only, raises naming the file ("error") or is left out with
    a warning ("skip"). A folder may hold ``materials.json``, mapping mesh file stems to a material
    (``model.MATERIALS``; the meshes it does not name are matte).
    """

    adversarial_dir: str
    household_dir: str
    scale: float = 1.0
    density_kg_m3: float = 500.0
    on_bad_mesh: str = "error"
    cache_dir: str | None = None
    decomposition: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_choice("objects.on_bad_mesh", self.on_bad_mesh, ON_BAD_MESH)
        self.scale = check_positive("objects.scale", self.scale)
        self.density_kg_m3 = check_positive("objects.density_kg_m3", self.density_kg_m3)
        self._params = DecompositionParams(**self.decomposition)
        self._files = {c: self._list(c, d) for c, d in
                       (("adversarial", self.adversarial_dir), ("household", self.household_dir))}
        self._materials = {c: self._read_materials(c, d) for c, d in
                           (("adversarial", self.adversarial_dir), ("household", self.household_dir))}
        self._meshes: dict[Path, trimesh.Trimesh | None] = {}
        self._models: dict[Path, ObjectModel | None] = {}

    @staticmethod
    def _list(category: str, folder: str) -> list[Path]:
        path = Path(folder).expanduser()
        if not path.is_dir():
            raise ValueError(f"objects.{category}_dir: {folder!r} is not a folder")
        files = sorted(p for p in path.iterdir() if p.suffix.lower() in MESH_SUFFIXES)
        if not files:
            raise ValueError(f"objects.{category}_dir: {folder!r} holds no {'/'.join(MESH_SUFFIXES)} file")
        return files

    @staticmethod
    def _read_materials(category: str, folder: str) -> dict[str, str]:
        path = Path(folder).expanduser() / "materials.json"
        if not path.exists():
            return {}
        try:
            materials = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise ValueError(f"objects.{category}_dir: {path} is not JSON ({exc})") from exc
        if not isinstance(materials, dict):
            raise ValueError(f"objects.{category}_dir: {path} must map mesh stems to materials, got {materials!r}")
        for stem, material in materials.items():
            if material not in MATERIALS:
                raise ValueError(f"objects.{category}_dir: {path}: {stem!r} has material {material!r}; "
                                 f"allowed: {MATERIALS}")
        return materials

    @property
    def _cache(self) -> Path:
        return Path(self.cache_dir).expanduser() if self.cache_dir else default_cache_dir()

    def _bad(self, path: Path, exc: Exception) -> None:
        if self.on_bad_mesh == "error":
            raise exc
        warnings.warn(f"skipping {exc}", stacklevel=3)
        self._models[path] = None

    def _mesh(self, path: Path) -> trimesh.Trimesh | None:
        """The mesh of ``path`` (read once), or None for a bad one when skipping."""
        if path not in self._meshes:
            try:
                self._meshes[path] = load_mesh(path, self.scale)
            except BadMeshError as exc:
                self._meshes[path] = None
                self._bad(path, exc)
        return self._meshes[path]

    def _model(self, category: str, path: Path) -> ObjectModel | None:
        """The object of ``path``, decomposed on first use; None for a bad one when skipping."""
        if path not in self._models:
            mesh = self._mesh(path)
            if mesh is None:
                return None
            try:
                parts = convex_decomposition(mesh, self._cache, self._params, name=str(path), on_slivers="raise")
            except DecompositionError as exc:
                self._bad(path, BadMeshError(str(exc)))
                return None
            self._models[path] = ObjectModel(name=path.stem, category=category, visual=mesh,
                                             collision_parts=tuple(parts), density_kg_m3=self.density_kg_m3,
                                             material=self._materials[category].get(path.stem, "matte"))
        return self._models[path]

    def _readable(self, category: str) -> list[Path]:
        """The files of a category whose mesh reads, in folder order (excluding those CoACD failed on)."""
        failed = {p for p, model in self._models.items() if model is None}
        usable = [p for p in self._files[category] if self._mesh(p) is not None and p not in failed]
        if not usable:
            raise ValueError(f"objects.{category}_dir: no usable mesh among {len(self._files[category])} files")
        return usable

    def models(self, category: str) -> list[ObjectModel]:
        """Every usable object of a category (decomposes all of them on first use)."""
        usable = [m for p in self._readable(category) if (m := self._model(category, p)) is not None]
        if not usable:
            raise ValueError(f"objects.{category}_dir: no usable mesh among {len(self._files[category])} files")
        return usable

    def sample(self, rng: np.random.Generator, num_adversarial: int, num_household: int) -> list[ObjectModel]:
        """Draw a pile's objects, without replacement while the folder lasts; only they are decomposed.

        A drawn mesh that CoACD fails on is left out (``on_bad_mesh="skip"``) and the category is
        drawn again from the rest, with the same generator: the same seed gives the same pile.
        """
        picks = []
        for category, n in (("adversarial", num_adversarial), ("household", num_household)):
            if n == 0:
                continue
            while True:
                pool = self._readable(category)
                chosen = [pool[i] for i in rng.choice(len(pool), size=n, replace=n > len(pool))]
                models = self._decompose(category, chosen)
                if all(m is not None for m in models):
                    picks += models
                    break
        return picks

    def _decompose(self, category: str, paths: list[Path]) -> list[ObjectModel | None]:
        """The objects of ``paths``, saying so (with a progress bar) when CoACD has to run."""
        missing = sorted({p for p in paths if p not in self._models and not is_prepared(self._mesh(p), self._cache,
                                                                                         self._params)})
        if not missing:
            return [self._model(category, p) for p in paths]
        from tqdm import tqdm

        log.warning("objects.%s_dir: %d sampled mesh(es) not yet decomposed; running CoACD now (about a minute "
                    "each; scripts/prepare_objects.py %s prepares a whole folder ahead, in parallel)",
                    category, len(missing), missing[0].parent)
        for path in tqdm(missing, desc=f"CoACD ({category})", unit="mesh"):
            self._model(category, path)
        return [self._model(category, p) for p in paths]
