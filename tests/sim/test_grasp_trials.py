"""Grasp trials (``scripts/grasp_trials.py``): the ground truth's grasps executed from one restored pile."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _tool():
    spec = importlib.util.spec_from_file_location("grasp_trials_script", ROOT / "scripts" / "grasp_trials.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_trials_restore_the_pile_record_the_grip_and_resume(tmp_path, capsys):
    tool = _tool()
    args = ["piles=1", "per_object=2", f"out={tmp_path}", 'app=["task.num_objects=3"]']
    assert tool.main(args) == 0
    records = [json.loads(line) for line in (tmp_path / "trials.jsonl").read_text().splitlines()]
    assert records, "the pile has ground-truth grasps"
    assert [r["trial"] for r in records] == list(range(len(records)))
    per_object = {}
    for r in records:
        per_object.setdefault(r["object"], []).append(r)
    assert max(len(v) for v in per_object.values()) == 2
    for r in records:
        assert r["reason"] in ("success", "missed", "dropped", "stuck", "collision", "timeout", "unreachable")
        assert (r["held"] is None) == (r["reason"] in ("missed", "collision", "timeout", "unreachable"))
        assert r["mass_kg"] > 0 and 0 < r["opening_m"] <= 0.08
    # every trial starts from the settled pile: nothing a trial did is left for the next one
    for trials in per_object.values():
        assert all(t["object_xyz"] == trials[0]["object_xyz"] for t in trials)
    assert any(r["success"] for r in records)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["trials"] == len(records) and summary["success"] == sum(r["success"] for r in records)
    # resumed: the file is complete, nothing runs again
    before = (tmp_path / "trials.jsonl").read_text()
    assert tool.main(args) == 0
    assert (tmp_path / "trials.jsonl").read_text() == before


def test_a_bad_override_names_the_field(tmp_path, capsys):
    tool = _tool()
    assert tool.main(["piles=0", f"out={tmp_path}"]) == 2
    assert "piles" in capsys.readouterr().err
