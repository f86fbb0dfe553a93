"""Table II and figures from a multirun folder or a table's archive.

    python scripts/report.py source=multirun/2026-12-14/18-00-00
    python scripts/report.py source=results/table2_2026-12-16_authors/records.jsonl.gz out=DIR

The shards of a row (runs that differ only in ``experiment.pile_start`` / ``experiment.piles``)
are merged into one row. Writes table2.md, table2.csv, comparisons.md / .csv (MVP against the
baselines, paired over piles), gamma.csv, reproduces.md / .csv (the paper's findings against
ours, mvp_tasks/experiment/findings.py), time_vs_objects.csv, per_pile.csv, fig5_camera_paths.png,
fig6_time_vs_objects.png and success_rates.png into the folder (or ``out``); ``archive=true``
also writes records.jsonl.gz, every run's config, piles and attempts in one file
(mvp_tasks/experiment/archive.py); ``reference=ARCHIVE`` also writes agreement.md, each row
against the same row's pile intervals in that table (mvp_tasks/experiment/agreement.py).
"""

from pathlib import Path

from mvp_tasks.cli import ToolError, run_tool
from mvp_tasks.experiment.agreement import write_agreement
from mvp_tasks.experiment.archive import ARCHIVE_NAME, load_runs, write_archive
from mvp_tasks.experiment.comparisons import write_comparisons, write_findings
from mvp_tasks.experiment.figures import (
    plot_paths_comparison,
    plot_success_rates,
    plot_time_vs_objects,
)
from mvp_tasks.experiment.report import rows_of, write_table
from mvp_tasks.experiment.rows import RowKey


def report(cfg) -> int:
    source = Path(cfg.source)
    if not (source.is_dir() or (source.is_file() and source.name.endswith(".jsonl.gz"))):
        raise ToolError(f"source={str(source)!r} is neither a folder nor a .jsonl.gz archive")
    if cfg.archive and not source.is_dir():
        raise ToolError("archive=true writes a folder's runs into one file: source must be a folder")
    files = load_runs(source)  # read once: the rows and the archive come from the same runs
    runs = rows_of(files)  # a ValueError names runs that are not shards of one row (printed by run_tool)
    if not runs:
        raise ToolError(f"source={str(source)!r}: no results.jsonl with attempts in it")
    out = Path(cfg.out) if cfg.out else (source if source.is_dir() else source.parent)
    out.mkdir(parents=True, exist_ok=True)
    md, csv_path = write_table(runs, out)
    comparisons = write_comparisons(runs, out)
    findings = write_findings(runs, out)
    figures = [plot_paths_comparison(runs, out / "fig5_camera_paths.png"),
               plot_time_vs_objects(runs, out / "fig6_time_vs_objects.png"),
               plot_success_rates(runs, out / "success_rates.png")]
    print(md.read_text())
    print(comparisons.read_text())
    print(findings.read_text())
    if cfg.reference:
        reference = Path(cfg.reference)
        if not reference.exists():
            raise ToolError(f"reference={str(reference)!r} does not exist")
        agreement = write_agreement(runs, rows_of(load_runs(reference)), str(reference), out)
        print(agreement.read_text())
    archive = [write_archive(source, out / ARCHIVE_NAME, lambda c: RowKey.of(c).label, files)] if cfg.archive else []
    for path in (csv_path, *figures, *archive):
        print(f"wrote {path}")
    return 0


def main(argv=None) -> int:
    return run_tool("report", __doc__, report, argv)


if __name__ == "__main__":
    raise SystemExit(main())
