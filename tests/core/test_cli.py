"""The tools' command line: Hydra's key=value grammar on conf/tools/<tool>.yaml, bad arguments named."""

import importlib.util
from pathlib import Path

import pytest

from mvp_tasks.cli import run_tool, tool_config

REPO = Path(__file__).resolve().parents[2]
TOOLS = sorted(p.stem for p in (REPO / "conf" / "tools").glob("*.yaml"))


def test_every_tool_script_has_its_config():
    scripts = {"average_checkpoints", "bench", "eval_ggcnn", "grasp_trials", "make_grasp_dataset", "prepare_objects",
               "report", "sensor_figure", "stress"}
    assert set(TOOLS) == scripts
    for name in TOOLS:
        assert (REPO / "scripts" / f"{name}.py").is_file()
        spec = importlib.util.spec_from_file_location(name, REPO / "scripts" / f"{name}.py")
        assert "run_tool" in spec.loader.get_data(spec.origin).decode()


@pytest.mark.parametrize("name", TOOLS)
def test_every_tool_config_composes_at_the_top_level(name):
    cfg = tool_config(name)
    assert "tools" not in cfg and len(cfg) >= 3


def _run(argv, capsys):
    seen = []
    code = run_tool("bench", "Speed figures.", lambda cfg: seen.append(cfg) or 0, argv)
    return code, seen, capsys.readouterr()


def test_overrides_reach_the_tool_and_bad_ones_are_named(capsys):
    code, seen, _ = _run(["repeats=3", "parts=[pick,arm]"], capsys)
    assert code == 0 and seen[0].repeats == 3 and list(seen[0].parts) == ["pick", "arm"]
    code, seen, out = _run(["repeat=3"], capsys)
    assert code == 2 and not seen
    assert "error: 'repeat' is not a key of bench (its keys: parts, repeats, json)" in out.err
    code, seen, out = _run(["--repeats", "3"], capsys)
    assert code == 2 and "'--repeats': the tools take key=value overrides, not flags" in out.err
    code, _, out = _run(["--help"], capsys)
    assert code == 0 and "Speed figures." in out.out and "repeats: 5" in out.out


def test_a_required_key_is_asked_for_and_a_tools_own_check_is_printed(capsys):
    assert run_tool("report", "", lambda cfg: cfg.source, []) == 2
    assert "error: source is required: give source=..." in capsys.readouterr().err

    def refuse(cfg):
        raise ValueError("repeats must be an integer >= 1, got 0")

    assert run_tool("bench", "", refuse, ["repeats=0"]) == 2
    assert "error: repeats must be an integer >= 1, got 0" in capsys.readouterr().err
