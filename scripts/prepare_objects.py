"""Decompose every mesh of the folders with CoACD ahead of a run.

    python scripts/prepare_objects.py 'folders=[DIR,DIR]' [scale=1.0] [jobs=-1] [strict=true]

Fills the cache that ``objects=mesh_dir`` reads (``$MVP_TASKS_CACHE`` or ``~/.cache/mvp_tasks``,
or ``cache_dir``), in parallel over the cores, with a progress bar (stderr) and a line per mesh
on stdout (its parts and time). A mesh that cannot be read, is empty or degenerate, or that
CoACD decomposes into slivers only is reported by name and skipped; ``strict=true`` makes any of
them fatal (exit 1). Use the same ``scale`` as the run's ``objects.scale``: the cache is keyed
by the scaled mesh.
"""

from __future__ import annotations

import sys
from pathlib import Path

from omegaconf import OmegaConf

from mvp_tasks.cli import ToolError, run_tool
from mvp_tasks.validation import check_bool, check_int, check_positive


def prepare(cfg) -> int:
    from tqdm import tqdm

    from mvp_tasks.objects.decomposition import DecompositionParams
    from mvp_tasks.objects.model import default_cache_dir
    from mvp_tasks.objects.prepare import mesh_files, prepare_folders

    folders = [Path(f) for f in (cfg.folders if OmegaConf.is_list(cfg.folders) else [cfg.folders])]
    scale = check_positive("scale", cfg.scale)
    jobs = check_int("jobs", cfg.jobs, -1)
    if jobs == 0:
        raise ToolError("jobs must be >= 1 or -1 (one per core), got 0")
    strict = check_bool("strict", cfg.strict)
    decomposition = OmegaConf.to_container(cfg.decomposition) if cfg.decomposition is not None else {}
    try:
        DecompositionParams(**decomposition)
    except TypeError as exc:
        raise ToolError(f"decomposition: {exc}") from exc
    files = mesh_files(folders)
    if not files:
        raise ToolError(f"folders={[str(f) for f in folders]}: no .obj / .stl / .ply file in them")
    cache = Path(cfg.cache_dir) if cfg.cache_dir else default_cache_dir()
    bad = []
    with tqdm(total=len(files), unit="mesh", desc="CoACD", file=sys.stderr) as bar:
        for p in prepare_folders(folders, cache, scale, decomposition, jobs):
            bar.update(1)
            if p.ok:
                bar.write(f"ok   {p.path}: {p.parts} part(s), {p.seconds:.1f} s" + (" (cached)" if p.cached else ""))
            else:
                bad.append(p)
                bar.write(f"BAD  {p.reason}")
    print(f"{len(files) - len(bad)} of {len(files)} meshes prepared in {cache}; "
          f"{len(bad)} bad" + (f": {', '.join(Path(p.path).name for p in bad)}" if bad else ""))
    return 1 if bad and strict else 0


def main(argv: list[str] | None = None) -> int:
    return run_tool("prepare_objects", __doc__, prepare, argv)


if __name__ == "__main__":
    raise SystemExit(main())
