"""Results written as they happen: one JSON line per attempt, flushed and fsynced.

A crash can at worst leave a partial last line; ``read_results`` drops it (and
``ResultsFile.open`` truncates it away), so a resumed run appends after the last whole
record and nothing is duplicated or lost.
"""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path

import numpy as np

from mvp_tasks.experiment.metrics import summarize

log = logging.getLogger(__name__)


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        return None if not np.isfinite(value) else float(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def read_results(path: Path) -> list[dict]:
    """Every whole record in a results file; a partial last line (a crash mid-write) is ignored."""
    path = Path(path)
    if not path.exists():
        return []
    records = []
    with path.open("rb") as f:
        for line in f:
            if not line.endswith(b"\n"):
                break
            records.append(json.loads(line))
    return records


def write_json_atomic(path: Path, data: dict) -> None:
    """Replace ``path`` with ``data`` as JSON, never leaving a half-written file."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with tmp.open("w") as f:
        json.dump(_jsonable(data), f, indent=2, sort_keys=False)
        f.flush()
        os.fsync(f.fileno())
    tmp.replace(path)


class ResultsFile:
    """Append-only JSON-lines file of attempt records."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.records = read_results(self.path)
        self._truncate_partial_line()
        self._file = self.path.open("a")

    def _truncate_partial_line(self) -> None:
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        whole = data.rfind(b"\n") + 1
        if whole != len(data):
            with self.path.open("r+b") as f:
                f.truncate(whole)

    def append(self, record: dict) -> None:
        """Write one record and make it durable before returning."""
        self._file.write(json.dumps(_jsonable(record)) + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())
        self.records.append(record)

    def close(self) -> None:
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


#: Attempt-record fields that must agree when a resumed run replays a recorded attempt.
REPLAY_FIELDS = ("success", "reason", "viewpoints")


class ResumableRun:
    """An experiment's folder, resumed where a previous run left it.

    ``results.jsonl`` (one line per attempt) and ``piles.jsonl`` (one per finished pile) are
    appended as they happen. A pile that finished is skipped (``is_finished``); a pile cut short
    is replayed from its start, deterministically: ``add_attempt`` writes only the attempts past
    those already recorded and checks that the replayed ones agree with their records, so no
    attempt is duplicated or lost, even after a kill in the middle of one.
    """

    def __init__(self, output_dir: Path):
        self.output_dir = Path(output_dir)
        self.output_dir.mkdir(parents=True, exist_ok=True)
        self.attempts = ResultsFile(self.output_dir / "results.jsonl")
        self.piles = ResultsFile(self.output_dir / "piles.jsonl")
        self._finished = {p["pile"] for p in self.piles.records}
        self._recorded: dict[int, list[dict]] = {}

    def is_finished(self, pile: int) -> bool:
        return pile in self._finished

    def add_attempt(self, record: dict) -> bool:
        """Write ``record`` unless a previous run recorded it (then check the replay); True if written."""
        pile = record["pile"]
        if pile not in self._recorded:  # what a previous run left of this pile, read once
            self._recorded[pile] = [r for r in self.attempts.records if r["pile"] == pile]
        recorded = self._recorded[pile]
        if record["attempt"] < len(recorded):
            check_replay(recorded[record["attempt"]], record)
            return False
        self.attempts.append(record)
        return True

    def finish_pile(self, summary: dict) -> None:
        self.piles.append(summary)
        self._finished.add(summary["pile"])

    def write_summary(self, config: dict | None = None) -> dict:
        """Rewrite ``summary.json``: the figures of every attempt so far, the finished piles'
        deliveries and the run's resolved ``config``. Returns it."""
        summary = summarize(self.attempts.records) if self.attempts.records else {"attempts": 0}
        summary["piles_finished"] = len(self.piles.records)
        summary["objects_picked"] = int(sum(p["picked"] for p in self.piles.records))
        summary["config"] = config or {}
        write_json_atomic(self.output_dir / "summary.json", summary)
        return summary

    def close(self) -> None:
        self.attempts.close()
        self.piles.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def check_replay(recorded: dict, replayed: dict) -> None:
    """Warn when a replayed attempt differs from its record in ``REPLAY_FIELDS`` (the record stands)."""
    diff = {k: (recorded.get(k), replayed.get(k)) for k in REPLAY_FIELDS if recorded.get(k) != replayed.get(k)}
    if diff:
        log.warning("pile %d attempt %d replayed differently from its record %s; the record stands",
                    recorded["pile"], recorded["attempt"], diff)
