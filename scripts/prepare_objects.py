"""Decompose every mesh of the folders with CoACD ahead of a run: ``python scripts/prepare_objects.py DIR...``.

Fills the cache that ``objects=mesh_dir`` reads (``$MVP_TASKS_CACHE`` or ``~/.cache/mvp_tasks``,
or --cache-dir), in parallel over the cores, with a progress bar (stderr) and a line per mesh on stdout (its
parts and time). A mesh that cannot be read, is empty or degenerate, or that CoACD decomposes into
slivers only is reported by name and skipped; ``--strict`` makes any of them fatal (exit 1).
Use the same --scale as the run's ``objects.scale``: the cache is keyed by the scaled mesh.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folders", nargs="+", type=Path, help="folders of .obj / .stl / .ply meshes (metres)")
    parser.add_argument("--scale", type=float, default=1.0, help="objects.scale of the runs (default 1)")
    parser.add_argument("--cache-dir", type=Path, default=None, help="default: $MVP_TASKS_CACHE or ~/.cache/mvp_tasks")
    parser.add_argument("--jobs", type=int, default=-1, help="worker processes (default -1: one per core)")
    parser.add_argument("--decomposition", type=json.loads, default={},
                        help='CoACD knobs as JSON, as objects.decomposition: \'{"threshold": 0.05}\'')
    parser.add_argument("--strict", action="store_true", help="exit 1 if any mesh is bad")
    args = parser.parse_args(argv)
    if not args.scale > 0:
        parser.error(f"--scale must be > 0, got {args.scale}")
    if args.jobs == 0 or args.jobs < -1:
        parser.error(f"--jobs must be >= 1 or -1 (one per core), got {args.jobs}")

    from tqdm import tqdm

    from mvp_tasks.objects.decomposition import DecompositionParams
    from mvp_tasks.objects.model import default_cache_dir
    from mvp_tasks.objects.prepare import mesh_files, prepare_folders

    try:
        DecompositionParams(**args.decomposition)
        files = mesh_files(args.folders)
    except (TypeError, ValueError) as exc:
        parser.error(str(exc))
    if not files:
        parser.error(f"no .obj / .stl / .ply file in {[str(f) for f in args.folders]}")
    cache = args.cache_dir or default_cache_dir()
    bad = []
    with tqdm(total=len(files), unit="mesh", desc="CoACD", file=sys.stderr) as bar:
        for p in prepare_folders(args.folders, cache, args.scale, args.decomposition, args.jobs):
            bar.update(1)
            if p.ok:
                bar.write(f"ok   {p.path}: {p.parts} part(s), {p.seconds:.1f} s" + (" (cached)" if p.cached else ""))
            else:
                bad.append(p)
                bar.write(f"BAD  {p.reason}")
    print(f"{len(files) - len(bad)} of {len(files)} meshes prepared in {cache}; "
          f"{len(bad)} bad" + (f": {', '.join(Path(p.path).name for p in bad)}" if bad else ""))
    return 1 if bad and args.strict else 0


if __name__ == "__main__":
    raise SystemExit(main())
