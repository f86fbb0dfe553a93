"""A table's runs in one compressed JSON-lines file: every run's config, piles and attempts.

    python scripts/report.py source=multirun/DIR archive=true        # also writes DIR/records.jsonl.gz
    python scripts/report.py source=DIR/records.jsonl.gz out=NEW     # the same tables, from the archive

and with pandas: ``pd.read_json("records.jsonl.gz", lines=True).query("record == 'attempt'")``.

Each line has a ``record`` kind and the ``run`` it belongs to (the run's folder, relative to the
multirun folder): ``run`` lines hold the run's resolved ``config``, ``pile`` lines one line of
its ``piles.jsonl``, ``attempt`` lines one line of its ``results.jsonl``; every line also
carries the ``row`` of Table II the run belongs to.
"""

from __future__ import annotations

import gzip
import json
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from mvp_tasks.experiment.results import read_results

ARCHIVE_NAME = "records.jsonl.gz"


@dataclass(frozen=True)
class RunFiles:
    """What a run folder holds: its resolved config, attempt records and pile records."""

    path: Path
    config: dict
    records: list[dict]
    piles: list[dict]


def run_folders(root: Path) -> Iterator[RunFiles]:
    """The run folders under ``root`` that hold at least one attempt, in path order."""
    for results in sorted(Path(root).rglob("results.jsonl")):
        records = read_results(results)
        if not records:
            continue
        summary = results.parent / "summary.json"
        config = json.loads(summary.read_text()).get("config", {}) if summary.exists() else {}
        yield RunFiles(results.parent, config, records, read_results(results.parent / "piles.jsonl"))


def write_archive(root: Path, out: Path, row_of, runs: Iterable[RunFiles] | None = None) -> Path:
    """Write every run under ``root`` (``runs``, when the caller has read them already) into the
    gzip JSON-lines file ``out``; ``row_of(config)`` names a run's Table II row (display text,
    e.g. ``RowKey.of(config).label``, :mod:`.rows`). Returns ``out``."""
    root, out = Path(root), Path(out)
    tmp = out.with_name(f".{out.name}.tmp")
    # no name and mtime 0 in the header: the same runs give the same bytes
    with open(tmp, "wb") as raw, gzip.GzipFile(filename="", fileobj=raw, mode="wb", mtime=0) as f:
        for run in run_folders(root) if runs is None else runs:
            name, row = run.path.relative_to(root).as_posix(), row_of(run.config)
            lines = [{"record": "run", "run": name, "row": row, "config": run.config}]
            lines += [{"record": "pile", "run": name, "row": row, **p} for p in run.piles]
            lines += [{"record": "attempt", "run": name, "row": row, **r} for r in run.records]
            for line in lines:
                f.write((json.dumps(line) + "\n").encode())
    tmp.replace(out)
    return out


def read_archive(path: Path) -> list[RunFiles]:
    """The runs of an archive written by :func:`write_archive`, in its order."""
    path = Path(path)
    runs: dict[str, RunFiles] = {}
    with gzip.open(path, "rt") as f:
        for number, text in enumerate(f, 1):
            line = json.loads(text)
            kind, name = line.pop("record", None), line.pop("run", None)
            line.pop("row", None)
            if kind == "run":
                runs[name] = RunFiles(path.parent / name, line["config"], [], [])
            elif kind in ("pile", "attempt") and name in runs:
                (runs[name].piles if kind == "pile" else runs[name].records).append(line)
            else:
                raise ValueError(f"{path}, line {number}: record {kind!r} of run {name!r} is not a "
                                 f"'run' line or a 'pile' / 'attempt' line after its run's")
    return [run for run in runs.values() if run.records]


def load_runs(source: Path) -> list[RunFiles]:
    """The runs of a multirun folder (:func:`run_folders`) or of an archive (:func:`read_archive`)."""
    source = Path(source)
    return read_archive(source) if source.is_file() else list(run_folders(source))
