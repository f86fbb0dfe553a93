"""The same seed gives the same attempts: one 3-object pile per controller, record for record
(wall and CPU times aside), against the records committed in ``tests/golden/<set>/``.

Exact equality holds only for the same arithmetic: the same torch, the same precision and the
same kernels (ATen's CPU capability; for bfloat16, whether oneDNN has AMX). So each set names the
machine it holds for, and the test compares against the set that matches this one: ``bf16``
(Intel CPUs with AMX, where ``perception.precision=auto`` runs bfloat16 on AMX tiles),
``bf16-avx512`` (AVX512-BF16 without AMX, as on an AMD EPYC of that kind: bfloat16 on other
kernels, other last bits) and ``fp32-avx2`` (float32 on the AVX2 kernels: an AVX2-only AMD EPYC,
or an AVX-512 machine without bfloat16 with ``ATEN_CPU_CAPABILITY=avx2 ONEDNN_MAX_CPU_ISA=AVX2``: the machine key
names both). On a machine no set matches, the test is skipped, not failed.

A set may name config ``overrides`` it was written with: a set that could not be rewritten after
a change of the defaults (no machine of its kind at hand) keeps the options that restore the
defaults it was written under, and still checks that nothing else moved; a set written before a
record field existed compares the fields it holds. A change that moves a
number on purpose rewrites the matching set, and says so in its commit:
``MVP_WRITE_GOLDEN=1 python -m pytest tests/sim/test_golden.py`` (it keeps the set's overrides,
and writes ``tests/golden/<precision>-<capability>/`` when no set matches).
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
#: What a record says the attempt cost the machine: never the same twice.
MACHINE_COSTS = ("wall_time_s", "cpu_time_s")


def _machine() -> dict:
    """What the arithmetic depends on: torch, the precision ``auto`` picks, ATen's kernels and
    whether oneDNN (the convolutions) runs its AVX-512 kernels and AMX tiles (unless
    ``ONEDNN_MAX_CPU_ISA`` caps it)."""
    cpuinfo = Path("/proc/cpuinfo")
    avx512 = cpuinfo.exists() and " avx512f" in cpuinfo.read_text()
    isa = os.environ.get("ONEDNN_MAX_CPU_ISA", "").upper()
    capped = bool(isa) and not isa.startswith(("AVX512", "AVX10", "ALL", "DEFAULT"))
    amx = cpuinfo.exists() and " amx_bf16" in cpuinfo.read_text()
    return {"torch": torch.__version__, "precision": resolve_precision("auto"),
            "cpu_capability": torch.backends.cpu.get_cpu_capability(), "onednn_avx512": bool(avx512 and not capped),
            "amx": bool(amx and not capped)}


def _golden_set() -> Path | None:
    """The folder of ``tests/golden`` whose ``machine`` (every key it names) is this machine's."""
    machine = _machine()
    for folder in sorted(p for p in GOLDEN.iterdir() if p.is_dir()):
        named = json.loads(next(folder.glob("*.json")).read_text())["machine"]
        if all(machine.get(k) == v for k, v in named.items()):
            return folder
    return None


def _records(output_dir: Path, controller: str, overrides: list[str]) -> list[dict]:
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["task.num_objects=3", "experiment.piles=1", f"controller={controller}",
                                           f"output_dir={output_dir}", *overrides])
    run(cfg)
    return [{k: v for k, v in r.items() if k not in MACHINE_COSTS} for r in read_results(output_dir / "results.jsonl")]


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_a_seeded_pile_gives_the_committed_records(tmp_path, controller):
    folder = _golden_set()
    if os.environ.get("MVP_WRITE_GOLDEN"):
        machine = _machine()
        folder = folder or GOLDEN / f"{machine['precision']}-{machine['cpu_capability'].lower()}"  # a new set
        folder.mkdir(exist_ok=True)
        path = folder / f"{controller}.json"
        overrides = json.loads(path.read_text()).get("overrides", []) if path.exists() else []
        records = _records(tmp_path, controller, overrides)
        path.write_text(json.dumps({"machine": machine, "overrides": overrides, "records": records}, indent=1) + "\n")
        return
    if folder is None:
        pytest.skip(f"no golden set in {GOLDEN} is for this machine, {_machine()}")
    golden = json.loads((folder / f"{controller}.json").read_text())
    records = _records(tmp_path, controller, golden.get("overrides", []))
    assert len(records) == len(golden["records"])
    for got, expected in zip(records, golden["records"]):
        got = {k: got.get(k) for k in expected}  # a set written before a field existed checks the ones it has
        assert got == expected, f"attempt {expected['attempt']}: " + ", ".join(
            k for k in expected if got.get(k) != expected[k])
