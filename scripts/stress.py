"""Settle N seeded piles and check the world: ``python scripts/stress.py [piles=1000] [KEY=VALUE ...]``.

Counts objects that escaped the bin, NaN or exploded states, the settle time (median, p99), the
largest residual penetration and the wall time, and writes ``piles.jsonl`` (one line per pile,
as it happens: a run into the same ``out`` resumes) and ``summary.json`` into ``out``, then
prints one line. The pile is the experiment's: ``task.*`` and ``objects.*`` override as for
run.py, e.g. ``objects=mesh_dir objects.adversarial_dir=DIR objects.household_dir=DIR``. Pile i
is pile i of every experiment with the same ``seed``.
"""

from __future__ import annotations

import multiprocessing as mp

from omegaconf import OmegaConf

from mvp_tasks.cli import run_tool
from mvp_tasks.validation import check_int


def stress(cfg) -> int:
    from mvp_tasks.experiment.stress import one_line, run_stress

    piles = check_int("piles", cfg.piles, 1)
    seed = check_int("seed", cfg.seed, 0)
    workers = mp.cpu_count() if cfg.workers is None else check_int("workers", cfg.workers, 1)
    world = {group: OmegaConf.to_container(cfg[group], resolve=True) for group in ("task", "objects")}
    print(one_line(run_stress(world, piles, seed, workers, cfg.out)))
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_tool("stress", __doc__, stress, argv)


if __name__ == "__main__":
    raise SystemExit(main())
