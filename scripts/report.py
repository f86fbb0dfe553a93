"""Table II and figures from a multirun folder: ``python scripts/report.py multirun/2026-12-14/18-00-00``,
or from a table's archive: ``python scripts/report.py results/table2_.../records.jsonl.gz --out DIR``.

The shards of a row (runs that differ only in ``experiment.pile_start`` / ``experiment.piles``)
are merged into one row. Writes table2.md, table2.csv, comparisons.md / .csv (MVP against the
baselines, paired over piles), time_vs_objects.csv, per_pile.csv, fig5_camera_paths.png, fig6_time_vs_objects.png and
success_rates.png into the folder (or --out); ``--archive`` also writes records.jsonl.gz, every
run's config, piles and attempts in one file (mvp_tasks/experiment/archive.py).
"""

import argparse
from pathlib import Path

from mvp_tasks.experiment.archive import ARCHIVE_NAME, write_archive
from mvp_tasks.experiment.figures import (
    plot_paths_comparison,
    plot_success_rates,
    plot_time_vs_objects,
)
from mvp_tasks.experiment.report import find_runs, row_of, write_comparisons, write_table


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("multirun_dir", type=Path,
                        help=f"a folder holding runs (each with results.jsonl), or a table's {ARCHIVE_NAME}")
    parser.add_argument("--out", type=Path, default=None, help="where to write (default: multirun_dir, "
                        "or the archive's folder)")
    parser.add_argument("--archive", action="store_true", help=f"also write {ARCHIVE_NAME} (from a folder)")
    args = parser.parse_args(argv)
    source = args.multirun_dir
    if not (source.is_dir() or (source.is_file() and source.name.endswith(".jsonl.gz"))):
        parser.error(f"multirun_dir {str(source)!r} is neither a folder nor a .jsonl.gz archive")
    if args.archive and not source.is_dir():
        parser.error("--archive writes a folder's runs into one file: give it a folder")
    try:
        runs = find_runs(source)
    except ValueError as error:
        parser.error(str(error))
    if not runs:
        parser.error(f"no results.jsonl with attempts in {str(source)!r}")
    out = args.out or (source if source.is_dir() else source.parent)
    out.mkdir(parents=True, exist_ok=True)
    md, csv_path = write_table(runs, out)
    comparisons = write_comparisons(runs, out)
    figures = [plot_paths_comparison(runs, out / "fig5_camera_paths.png"),
               plot_time_vs_objects(runs, out / "fig6_time_vs_objects.png"),
               plot_success_rates(runs, out / "success_rates.png")]
    print(md.read_text())
    print(comparisons.read_text())
    archive = [write_archive(source, out / ARCHIVE_NAME, lambda c: row_of(c)[0])] if args.archive else []
    for path in (csv_path, *figures, *archive):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
