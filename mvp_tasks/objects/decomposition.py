"""Convex decomposition with CoACD, sanitised, test-built, and cached on disk.

CoACD (Wei et al., SIGGRAPH 2022) is slow on a non-convex mesh, so every result is cached,
keyed by the mesh's content and the parameters: a second run decomposes nothing. CoACD can
emit sliver hulls that crash PhysX when loaded together; hulls are sanitised (re-hulled,
slivers dropped) and the set is test-built in a child process, so a crash there never takes
the caller down, before anything is cached.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import subprocess
import sys
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import trimesh

from mvp_tasks.validation import check_in_range

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class DecompositionParams:
    """CoACD's main knobs, plus the sanitiser's thresholds."""

    threshold: float = 0.08
    max_convex_hull: int = 16
    preprocess_resolution: int = 30
    resolution: int = 1000
    seed: int = 0
    min_hull_volume_m3: float = 1e-8
    min_hull_thickness_m: float = 0.001

    def __post_init__(self) -> None:
        check_in_range("objects.decomposition.threshold", self.threshold, 0.01, 1.0)
        if self.max_convex_hull < 1 and self.max_convex_hull != -1:
            raise ValueError(f"objects.decomposition.max_convex_hull must be >= 1 or -1 (no limit), "
                             f"got {self.max_convex_hull!r}")


def sanitise_hulls(hulls: list[trimesh.Trimesh], params: DecompositionParams) -> list[trimesh.Trimesh]:
    """Re-hull every part and drop slivers: too small a volume or too thin a smallest extent."""
    clean = []
    for hull in hulls:
        if len(hull.vertices) < 4 or not np.all(np.isfinite(hull.vertices)):
            continue
        try:
            h = trimesh.Trimesh(vertices=np.asarray(hull.vertices, dtype=np.float64)).convex_hull
        except Exception:  # qhull refuses degenerate (flat) point sets
            continue
        if h.volume < params.min_hull_volume_m3:
            continue
        thickness = np.min(trimesh.bounds.oriented_bounds(h)[1])
        if thickness < params.min_hull_thickness_m:
            continue
        clean.append(h)
    return clean


_TEST_BUILD = """
import sys, numpy as np, sapien
data = np.load(sys.argv[1])
scene = sapien.Scene()
scene.set_timestep(0.01)
scene.add_ground(0.0)
material = sapien.physx.PhysxMaterial(0.5, 0.5, 0.0)
body = sapien.physx.PhysxRigidDynamicComponent()
for k in sorted(k for k in data.files if k.startswith("v")):
    shape = sapien.physx.PhysxCollisionShapeConvexMesh(
        vertices=data[k].astype(np.float32), scale=np.ones(3, np.float32), material=material)
    shape.set_density(500.0)
    body.attach(shape)
entity = sapien.Entity()
entity.add_component(body)
entity.set_pose(sapien.Pose([0, 0, 0.3]))
scene.add_entity(entity)
for _ in range(50):
    scene.step()
assert np.all(np.isfinite(entity.pose.p)), entity.pose
"""


def physx_test_build(hulls: list[trimesh.Trimesh]) -> bool:
    """Load all hulls into one PhysX body and drop it on a ground, in a child process."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "hulls.npz"
        np.savez(path, **{f"v{i:03d}": h.vertices for i, h in enumerate(hulls)})
        result = subprocess.run([sys.executable, "-c", _TEST_BUILD, str(path)],
                                capture_output=True, text=True, timeout=120)
    if result.returncode != 0:
        log.warning("test build of %d hulls failed (exit %d): %s", len(hulls), result.returncode,
                    result.stderr.strip().splitlines()[-1:] or "")
    return result.returncode == 0


class DecompositionError(ValueError):
    """CoACD gave no hull that survives the sanitiser and a PhysX test build (only slivers)."""


def cache_path(mesh: trimesh.Trimesh, cache_dir: Path, params: DecompositionParams) -> Path:
    """Where the decomposition of ``mesh`` with ``params`` is cached."""
    return Path(cache_dir) / "coacd" / f"{cache_key(mesh, params)}.npz"


def is_prepared(mesh: trimesh.Trimesh, cache_dir: Path, params: DecompositionParams | None = None) -> bool:
    """Whether ``convex_decomposition`` would answer without running CoACD (convex, or cached)."""
    return bool(mesh.is_convex) or cache_path(mesh, cache_dir, params or DecompositionParams()).exists()


def cache_key(mesh: trimesh.Trimesh, params: DecompositionParams) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    h.update(json.dumps(asdict(params), sort_keys=True).encode())
    return h.hexdigest()[:32]


def convex_decomposition(mesh: trimesh.Trimesh, cache_dir: Path, params: DecompositionParams | None = None,
                         name: str = "mesh", on_slivers: str = "hull") -> list[trimesh.Trimesh]:
    """Convex parts of ``mesh`` (metres): the mesh itself when convex, otherwise CoACD's hulls.

    Cached in ``cache_dir/coacd/<key>.npz``. When every hull is rejected (slivers), the mesh's
    convex hull stands in with a warning (``on_slivers="hull"``, cached so), or
    ``DecompositionError`` names the mesh (``"raise"``, nothing cached).
    """
    if on_slivers not in ("hull", "raise"):
        raise ValueError(f"on_slivers must be 'hull' or 'raise', got {on_slivers!r}")
    params = params or DecompositionParams()
    if mesh.is_convex:
        return [mesh.convex_hull]
    path = cache_path(mesh, cache_dir, params)
    if path.exists():
        with np.load(path) as data:
            n = int(data["count"])
            return [trimesh.Trimesh(vertices=data[f"v{i}"], faces=data[f"f{i}"]) for i in range(n)]

    import coacd  # deferred: only a cache miss pays for the import

    coacd.set_log_level("error")
    result = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)),
        threshold=params.threshold, max_convex_hull=params.max_convex_hull,
        preprocess_resolution=params.preprocess_resolution, resolution=params.resolution, seed=params.seed,
    )
    hulls = sanitise_hulls([trimesh.Trimesh(vertices=v, faces=f) for v, f in result], params)
    if not hulls or not physx_test_build(hulls):
        if on_slivers == "raise":
            raise DecompositionError(f"{name}: CoACD gave no usable hulls (slivers only)")
        log.warning("%s: CoACD gave no usable hulls; using the convex hull of the whole mesh", name)
        hulls = [mesh.convex_hull]
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {"count": np.array(len(hulls))}
    for i, h in enumerate(hulls):
        arrays[f"v{i}"], arrays[f"f{i}"] = h.vertices, h.faces
    tmp = path.with_suffix(f".tmp{os.getpid()}.npz")
    np.savez_compressed(tmp, **arrays)
    tmp.replace(path)
    return hulls
