"""Results files survive crashes; Table II metrics are computed as the paper defines them."""

import json
import math

import pytest

from mvp_tasks.experiment.metrics import mpph, summarize, wilson_interval
from mvp_tasks.experiment.results import ResultsFile, read_results, write_json_atomic


def test_wilson_interval_matches_known_values():
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-4)
    assert hi == pytest.approx(0.9433, abs=1e-4)
    assert wilson_interval(0, 5)[0] == 0.0
    assert wilson_interval(5, 5)[1] == pytest.approx(1.0)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))
    with pytest.raises(ValueError, match="successes"):
        wilson_interval(6, 5)


def test_mpph_is_3600_over_mean_time_times_success_rate():
    # the paper's MVP gamma = 0.2 row: 79 %, 9.2 s -> 309 (they print 308, from unrounded values)
    assert mpph(9.2, 0.79) == pytest.approx(309.1, abs=0.1)


def test_summary_fields():
    records = [
        {"pile": 0, "success": True, "sim_time_s": 10.0, "viewpoints": 40, "reason": "success"},
        {"pile": 0, "success": False, "sim_time_s": 8.0, "viewpoints": 30, "reason": "missed"},
        {"pile": 1, "success": True, "sim_time_s": 12.0, "viewpoints": 50, "reason": "success"},
    ]
    s = summarize(records)
    assert (s["attempts"], s["successes"], s["piles"]) == (3, 2, 2)
    assert s["success_rate"] == pytest.approx(2 / 3)
    assert s["mean_time_s"] == pytest.approx(10.0)
    assert s["mpph"] == pytest.approx(240.0)
    assert s["mean_viewpoints"] == pytest.approx(40.0)
    assert s["reasons"] == {"success": 2, "missed": 1}
    assert s["success_rate_ci95"][0] < 2 / 3 < s["success_rate_ci95"][1]
    assert s["no_grasp"] == 0


def test_a_pile_ending_without_a_grasp_is_not_an_attempt():
    records = [
        {"pile": 0, "success": True, "sim_time_s": 10.0, "viewpoints": 40, "reason": "success"},
        {"pile": 0, "success": False, "sim_time_s": 3.0, "viewpoints": 30, "reason": "no_grasp"},
    ]
    s = summarize(records)
    assert (s["attempts"], s["successes"], s["no_grasp"], s["piles"]) == (1, 1, 1, 1)
    assert s["success_rate"] == 1.0 and s["mean_time_s"] == 10.0 and s["mean_viewpoints"] == 40.0
    assert s["reasons"] == {"success": 1, "no_grasp": 1}


def test_results_file_drops_a_partial_last_line_and_appends_after_it(tmp_path):
    path = tmp_path / "results.jsonl"
    with ResultsFile(path) as results:
        results.append({"attempt": 0, "x": 1.5})
        results.append({"attempt": 1, "x": float("nan")})
    with path.open("a") as f:
        f.write('{"attempt": 2, "x"')  # killed mid-write
    assert [r["attempt"] for r in read_results(path)] == [0, 1]
    with ResultsFile(path) as results:
        assert len(results.records) == 2
        results.append({"attempt": 2, "x": 3})
    lines = path.read_text().splitlines()
    assert [json.loads(line)["attempt"] for line in lines] == [0, 1, 2]
    assert json.loads(lines[1])["x"] is None  # NaN is written as null, valid JSON


def test_write_json_atomic(tmp_path):
    write_json_atomic(tmp_path / "s.json", {"a": 1})
    write_json_atomic(tmp_path / "s.json", {"a": 2})
    assert json.loads((tmp_path / "s.json").read_text()) == {"a": 2}
    assert list(tmp_path.iterdir()) == [tmp_path / "s.json"]


def test_reach_statistics_count_edge_low_and_capped_positions():
    from mvp_tasks.experiment.metrics import reach_statistics

    path = [[0.0, 0.0, 0.50], [0.0, 0.07, 0.47],  # a step with vertical share 0.03 / 0.0763: not capped
            [0.0, 0.1, 0.40], [0.0, 0.146, 0.24], [0.0, 0.146, 0.24]]  # vertical 0.16: not capped; none
    capped = [[0.0, 0.0, 0.3], [0.0954, 0.0, 0.27]]  # vertical share 0.03 / 0.1 = 0.3
    moved = reach_statistics([{"trajectory": path}, {"trajectory": capped}, {"trajectory": None}])
    assert moved["edge_share"] == pytest.approx(2 / 7) and moved["low_share"] == pytest.approx(2 / 7)
    assert moved["capped_share"] == pytest.approx(1 / 4)  # 4 moving steps, the still one left out
