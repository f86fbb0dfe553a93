"""Preparing mesh folders ahead of a run: every mesh read, checked and decomposed with CoACD.

``prepare_mesh`` handles one file and never raises for a bad mesh: it reports why (unreadable,
empty, degenerate, slivers only). ``prepare_folders`` runs it over every mesh of the folders in
parallel worker processes (joblib), so that the cache ``objects=mesh_dir`` reads is full before
the first pile.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from mvp_tasks.objects.decomposition import (
    DecompositionError,
    DecompositionParams,
    convex_decomposition,
    is_prepared,
)
from mvp_tasks.objects.mesh_dir import MESH_SUFFIXES, BadMeshError, load_mesh


@dataclass(frozen=True)
class Prepared:
    """What preparing one mesh file gave: ``ok``; the number of convex ``parts``; whether the cache
    already held it (``cached``); the wall ``seconds``; ``reason`` for a bad mesh."""

    path: str
    ok: bool
    parts: int = 0
    cached: bool = False
    seconds: float = 0.0
    reason: str = ""


def mesh_files(folders: list[Path]) -> list[Path]:
    """Every .obj / .stl / .ply file of the folders, sorted; a folder that is not one raises."""
    files = []
    for folder in folders:
        folder = Path(folder).expanduser()
        if not folder.is_dir():
            raise ValueError(f"{str(folder)!r} is not a folder")
        files += sorted(p for p in folder.iterdir() if p.suffix.lower() in MESH_SUFFIXES)
    return files


def prepare_mesh(path: Path, cache_dir: Path, scale: float = 1.0, params: dict | None = None) -> Prepared:
    """Read, check and decompose one mesh file into ``cache_dir`` as ``objects=mesh_dir`` would."""
    start = time.perf_counter()
    decomposition = DecompositionParams(**(params or {}))
    try:
        mesh = load_mesh(Path(path), scale)
        cached = is_prepared(mesh, cache_dir, decomposition)
        parts = convex_decomposition(mesh, cache_dir, decomposition, name=str(path), on_slivers="raise")
    except (BadMeshError, DecompositionError) as exc:
        return Prepared(str(path), False, seconds=time.perf_counter() - start, reason=str(exc))
    return Prepared(str(path), True, len(parts), cached, time.perf_counter() - start)


def prepare_folders(folders: list[Path], cache_dir: Path, scale: float = 1.0, params: dict | None = None,
                    jobs: int = -1) -> Iterator[Prepared]:
    """``prepare_mesh`` over every mesh of ``folders`` on ``jobs`` processes (-1: one per core), as they finish."""
    from joblib import Parallel, delayed

    files = mesh_files(folders)
    run = Parallel(n_jobs=jobs, return_as="generator_unordered")
    yield from run(delayed(prepare_mesh)(path, cache_dir, scale, params) for path in files)

