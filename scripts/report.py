"""Table II and figures from a multirun folder: ``python scripts/report.py multirun/2026-12-14/18-00-00``.

The shards of a row (runs that differ only in ``experiment.pile_start`` / ``experiment.piles``)
are merged into one row. Writes table2.md, table2.csv, comparisons.md / .csv (MVP against the
baselines, paired over piles), time_vs_objects.csv, per_pile.csv, fig5_camera_paths.png, fig6_time_vs_objects.png and
success_rates.png into the folder (or --out).
"""

import argparse
from pathlib import Path

from mvp_tasks.experiment.figures import (
    plot_paths_comparison,
    plot_success_rates,
    plot_time_vs_objects,
)
from mvp_tasks.experiment.report import find_runs, write_comparisons, write_table


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("multirun_dir", type=Path, help="a folder holding runs (each with results.jsonl)")
    parser.add_argument("--out", type=Path, default=None, help="where to write (default: multirun_dir)")
    args = parser.parse_args(argv)
    if not args.multirun_dir.is_dir():
        parser.error(f"multirun_dir {str(args.multirun_dir)!r} is not a folder")
    try:
        runs = find_runs(args.multirun_dir)
    except ValueError as error:
        parser.error(str(error))
    if not runs:
        parser.error(f"no results.jsonl with attempts under {str(args.multirun_dir)!r}")
    out = args.out or args.multirun_dir
    out.mkdir(parents=True, exist_ok=True)
    md, csv_path = write_table(runs, out)
    comparisons = write_comparisons(runs, out)
    figures = [plot_paths_comparison(runs, out / "fig5_camera_paths.png"),
               plot_time_vs_objects(runs, out / "fig6_time_vs_objects.png"),
               plot_success_rates(runs, out / "success_rates.png")]
    print(md.read_text())
    print(comparisons.read_text())
    for path in (csv_path, *figures):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
