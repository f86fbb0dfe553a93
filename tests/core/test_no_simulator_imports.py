"""The numeric core imports without the simulator: neither sapien nor mani_skill is loaded."""

from __future__ import annotations

import subprocess
import sys

import pytest

CORE = ("mvp_tasks.mapping.grid_map", "mvp_tasks.mapping.single_frame", "mvp_tasks.planning.mvp",
        "mvp_tasks.planning.baselines", "mvp_tasks.perception.ggcnn", "mvp_tasks.perception.preprocessing",
        "mvp_tasks.perception.networks", "mvp_tasks.perception.weights", "mvp_tasks.arm.timing",
        "mvp_tasks.arm.clearance", "mvp_tasks.arm.push_planning", "mvp_tasks.experiment.statistics",
        "mvp_tasks.experiment.metrics")


@pytest.mark.parametrize("module", CORE)
def test_core_module_does_not_import_the_simulator(module):
    probe = (f"import sys, importlib; importlib.import_module({module!r}); "
             "loaded = sorted({m.split('.')[0] for m in sys.modules} & {'sapien', 'mani_skill'}); "
             "print(','.join(loaded))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "", f"{module} loads {out.stdout.strip()}"


def test_importing_the_tasks_registers_clutter_bin():
    probe = ("import mvp_tasks.tasks, gymnasium as gym; "
             "print('ClutterBin-v1' in gym.registry)")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "True"
