"""The same seed gives the same attempts: one 3-object pile per controller, record for record
(wall times aside), against the records committed in ``tests/golden/``.

A change that moves a number on purpose rewrites them, and says so in its commit:
``MVP_WRITE_GOLDEN=1 python -m pytest tests/sim/test_golden.py``. The network's arithmetic
depends on the CPU (bfloat16 where it has AMX or AVX512-BF16) and on torch: on another kind of
machine the test is skipped, not failed.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

from mvp_tasks.experiment.app import run
from mvp_tasks.experiment.results import read_results
from mvp_tasks.perception.runtime import resolve_precision

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden"
CONTROLLERS = ("mvp", "single_view", "no_exploration", "fixed_25", "fixed_50")


def _machine() -> dict:
    return {"torch": torch.__version__, "precision": resolve_precision("auto")}


def _records(output_dir: Path, controller: str) -> list[dict]:
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["task.num_objects=3", "experiment.piles=1",
                                           f"controller={controller}", f"output_dir={output_dir}"])
    run(cfg)
    return [{k: v for k, v in r.items() if "wall" not in k} for r in read_results(output_dir / "results.jsonl")]


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_a_seeded_pile_gives_the_committed_records(tmp_path, controller):
    path = GOLDEN / f"{controller}.json"
    records = _records(tmp_path, controller)
    if os.environ.get("MVP_WRITE_GOLDEN"):
        path.write_text(json.dumps({"machine": _machine(), "records": records}, indent=1) + "\n")
        return
    golden = json.loads(path.read_text())
    if golden["machine"] != _machine():
        pytest.skip(f"golden records are from {golden['machine']}, this machine is {_machine()}")
    assert len(records) == len(golden["records"])
    for got, expected in zip(records, golden["records"]):
        assert got == expected, f"attempt {expected['attempt']}: " + ", ".join(
            k for k in expected if got.get(k) != expected[k])
