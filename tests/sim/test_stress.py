"""scripts/stress.py on a few piles: the figures, the files, resuming."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

from mvp_tasks.experiment.results import read_results

ROOT = Path(__file__).resolve().parents[2]


def _stress_main():
    spec = importlib.util.spec_from_file_location("stress_script", ROOT / "scripts" / "stress.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.main


def test_stress_settles_piles_and_resumes(tmp_path, capsys):
    main = _stress_main()
    assert main(["task.num_objects=6", "piles=2", "workers=1", f"out={tmp_path}"]) == 0
    first = read_results(tmp_path / "piles.jsonl")
    assert sorted(r["pile"] for r in first) == [0, 1]
    for r in first:
        assert r["objects"] == 6 and r["escaped"] == 0 and not r["nan"] and not r["exploded"]
        assert 0 < r["settle_s"] <= 10 and 0 <= r["max_penetration_m"] < 0.02
    assert main(["task.num_objects=6", "piles=3", "workers=1", f"out={tmp_path}"]) == 0
    records = read_results(tmp_path / "piles.jsonl")
    assert sorted(r["pile"] for r in records) == [0, 1, 2] and records[:2] == first  # nothing redone
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["piles"] == 3 and summary["objects"] == 18 and summary["escaped_objects"] == 0
    assert summary["nan_piles"] == 0 and summary["settle_s_median"] > 0
    assert "3 piles, 18 objects: 0 escaped" in capsys.readouterr().out
    assert main(["piles=0", f"out={tmp_path}"]) == 2
    assert "piles must be an integer >= 1, got 0" in capsys.readouterr().err
