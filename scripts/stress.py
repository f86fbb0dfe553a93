"""Settle N seeded piles and check the world: ``python scripts/stress.py [--piles 1000] [OVERRIDE ...]``.

Counts objects that escaped the bin, NaN or exploded states, the settle time (median, p99), the
largest residual penetration and the wall time, and writes ``piles.jsonl`` (one line per pile,
as it happens: a run into the same --out resumes) and ``summary.json`` into --out, then prints
one line. Hydra overrides pick the objects, e.g. ``objects=mesh_dir objects.adversarial_dir=DIR
objects.household_dir=DIR``. Pile i is pile i of every experiment with the same --seed.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("overrides", nargs="*", help="Hydra overrides of the task / objects groups")
    parser.add_argument("--piles", type=int, default=1000, help="how many piles (default 1000)")
    parser.add_argument("--seed", type=int, default=0, help="experiment.seed the pile seeds derive from")
    parser.add_argument("--workers", type=int, default=mp.cpu_count(), help="processes (default: one per core)")
    parser.add_argument("--out", type=Path, default=Path("outputs/stress"), help="folder for the results")
    args = parser.parse_args(argv)
    if args.piles < 1:
        parser.error(f"--piles must be >= 1, got {args.piles}")
    if args.workers < 1:
        parser.error(f"--workers must be >= 1, got {args.workers}")

    from mvp_tasks.experiment.stress import one_line, run_stress

    print(one_line(run_stress(args.overrides, args.piles, args.seed, args.workers, args.out)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
