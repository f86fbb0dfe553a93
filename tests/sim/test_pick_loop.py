"""The whole pick loop on small piles: results files, sane values, resume after a kill, bad overrides."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from mvp_tasks.experiment.app import run
from mvp_tasks.experiment.results import read_results

ROOT = Path(__file__).resolve().parents[2]
RECORD_FIELDS = {"pile", "attempt", "objects_in_bin", "success", "reason", "sim_time_s", "viewpoints", "quality",
                 "entropy", "trajectory", "wall_time_s", "cpu_time_s", "moved"}
SUMMARY_FIELDS = {"attempts", "successes", "success_rate", "success_rate_ci95", "mean_time_s", "mpph",
                  "mean_viewpoints", "config"}
SMALL = ["task.num_objects=3", "experiment.piles=1"]


def _run(output_dir: Path, overrides: list[str]) -> dict:
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=[*SMALL, f"output_dir={output_dir}", *overrides])
    return run(cfg)


@pytest.mark.parametrize("controller", ["single_view", "mvp"])
def test_a_three_object_pile_runs_to_the_end(tmp_path, controller):
    summary = _run(tmp_path, [f"controller={controller}"])
    records = read_results(tmp_path / "results.jsonl")
    piles = read_results(tmp_path / "piles.jsonl")
    assert len(piles) == 1 and piles[0]["end"] in {"bin_empty", "max_attempts", "max_consecutive_failures", "no_grasp"}
    assert 1 <= len(records) <= 6
    assert all(RECORD_FIELDS <= set(r) for r in records)
    assert SUMMARY_FIELDS <= set(summary)
    saved = json.loads((tmp_path / "summary.json").read_text())
    executed = [r for r in records if r["reason"] != "no_grasp"]
    assert saved["attempts"] == len(executed) and saved["no_grasp"] == len(records) - len(executed)
    assert saved["config"]["controller"]["_target_"].endswith("Policy")
    assert [r["attempt"] for r in records] == list(range(len(records)))
    assert records[0]["objects_in_bin"] == 3
    assert sum(r["success"] for r in records) == piles[0]["picked"]
    assert sum(len(r["delivered"]) for r in records) == piles[0]["fate_counts"]["delivered"] == piles[0]["picked"]
    assert sum(piles[0]["fate_counts"].values()) == records[0]["objects_in_bin"] == len(piles[0]["fates"])
    assert set(piles[0]["left"]) == {n for n, f in piles[0]["fates"].items() if f == "in_bin"}
    assert set(piles[0]["fates"]) <= set(piles[0]["materials"])
    grasped = [r for r in records if r["reason"] != "no_grasp"]
    assert all(0.0 <= r["quality"] <= 1.0 for r in grasped)
    if controller == "single_view":
        assert all(r["viewpoints"] == 1 for r in records)
    else:
        assert all(r["sim_time_s"] > 3.0 for r in grasped)
        assert all(r["viewpoints"] > 10 for r in records)
        assert all(len(r["trajectory"]) >= r["viewpoints"] for r in records)
    assert (tmp_path / "trajectories.png").stat().st_size > 0


def test_fixed_spiral_takes_at_least_its_views(tmp_path):
    _run(tmp_path, ["controller=fixed_25", "experiment.max_attempts=1"])
    (record,) = read_results(tmp_path / "results.jsonl")
    assert record["viewpoints"] >= 25


def _app(out: Path, *overrides: str) -> subprocess.Popen:
    env = dict(os.environ, HYDRA_FULL_ERROR="0")
    return subprocess.Popen([sys.executable, str(ROOT / "scripts" / "run.py"), *SMALL, "controller=single_view",
                             "experiment.max_consecutive_failures=6", f"hydra.run.dir={out}", *overrides],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _essential(records):
    return [{k: r[k] for k in ("pile", "attempt", "success", "reason", "sim_time_s", "viewpoints", "grasp")}
            for r in records]


def test_a_run_killed_after_two_attempts_resumes_to_the_same_attempts(tmp_path):
    reference = _app(tmp_path / "whole")
    killed = _app(tmp_path / "resumed")
    results = tmp_path / "resumed" / "results.jsonl"
    deadline = time.monotonic() + 240
    while len(read_results(results)) < 2 and killed.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    killed.send_signal(signal.SIGKILL)
    killed.communicate()
    assert len(read_results(results)) >= 2, "the run should have written two attempts before the kill"
    resumed = _app(tmp_path / "resumed")
    assert resumed.wait(timeout=300) == 0, resumed.stderr.read()
    assert reference.wait(timeout=300) == 0, reference.stderr.read()
    whole = read_results(tmp_path / "whole" / "results.jsonl")
    again = read_results(results)
    assert len(whole) >= 3
    assert _essential(again) == _essential(whole)


@pytest.mark.parametrize(("override", "words"), [
    ("controller=nope", ["controller", "nope", "single_view"]),
    ("controller.gamma=-1", ["controller", "gamma", "-1"]),
    ("experiment.piles=0", ["experiment.piles", "0"]),
])
def test_bad_overrides_are_rejected_before_any_simulation(tmp_path, override, words):
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "run.py"), override, f"hydra.run.dir={tmp_path}"],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    for word in words:
        assert word in proc.stderr, proc.stderr
    assert not (tmp_path / "results.jsonl").exists()


@pytest.mark.parametrize(("override", "message"), [
    ("task.wave_size=abc", r"task: task.wave_size must be an integer >= 1, got 'abc'"),
    ("task.max_respawns=-1", r"task: task.max_respawns must be an integer >= 0, got -1"),
    ("task.num_adversarial=30", r"task: task.num_adversarial must be at most task.num_objects=20, got 30"),
    ("task.drop_bin_wall_height_m=0.2", r"task: task.drop_bin_wall_height_m must be a number in \(0, 0.13\] m, got 0.2"),
])
def test_bad_task_values_are_named_before_the_scene_is_built(override, message):
    from mvp_tasks.experiment.app import ConfigError, build

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=[override])
    with pytest.raises(ConfigError, match=message):
        build(cfg)


def test_record_video_writes_the_attempts(tmp_path):
    _run(tmp_path, ["controller=single_view", "experiment.max_attempts=1", "experiment.record_video=true"])
    (video,) = (tmp_path / "videos").glob("*.mp4")
    import cv2

    capture = cv2.VideoCapture(str(video))
    frames = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
    ok, image = capture.read()
    capture.release()
    assert ok and frames >= 2 and image.shape[1] > image.shape[0]  # overview beside the depth frame


def test_two_shards_of_a_row_merge_to_the_unsharded_run(tmp_path):
    from mvp_tasks.experiment.report import find_runs

    tiny = ["task.num_objects=2", "experiment.max_attempts=2", "controller=single_view"]
    _run(tmp_path / "whole", [*tiny, "experiment.piles=2"])
    for start in (0, 1):
        _run(tmp_path / "shards" / str(start), [*tiny, "experiment.piles=1", f"experiment.pile_start={start}"])
    (whole,), (merged,) = find_runs(tmp_path / "whole"), find_runs(tmp_path / "shards")

    def comparable(records):
        return [{k: v for k, v in r.items() if k not in ("wall_time_s", "cpu_time_s")} for r in records]

    assert [r["pile"] for r in merged.records] == [r["pile"] for r in whole.records]
    assert {r["pile"] for r in merged.records} == {0, 1}
    assert comparable(merged.records) == comparable(whole.records)
    assert merged.piles == whole.piles and merged.summary == whole.summary


def test_a_transparent_object_the_map_never_sees_is_grasped_where_its_depth_goes_missing(tmp_path):
    lone = ["task.num_adversarial=0", "objects.transparent_share=1.0", "objects.black_share=0.0",
            "controller=single_view", "experiment.max_attempts=1"]
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["task.num_objects=1", "experiment.piles=1", f"output_dir={tmp_path}",
                                           *lone, "experiment.grasp_missing_depth=true"])
    run(cfg)
    (record,) = read_results(tmp_path / "results.jsonl")
    (pile,) = read_results(tmp_path / "piles.jsonl")
    assert set(pile["materials"].values()) == {"transparent"}
    assert record["reason"] != "no_grasp" and record["source"] == "missing_depth"
    assert record["target_object"] == next(iter(pile["materials"]))  # the grasp's centre lies over it
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["task.num_objects=1", "experiment.piles=1",
                                           f"output_dir={tmp_path / 'without'}", *lone])
    run(cfg)
    (record,) = read_results(tmp_path / "without" / "results.jsonl")
    assert record["reason"] == "no_grasp" and record["detail"] == "no cell the map may pick"
