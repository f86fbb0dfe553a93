"""The attempt record: built in one typed step, written as the JSON line the reports read."""

import numpy as np
import pytest

from mvp_tasks.datatypes import GRASP_REASONS
from mvp_tasks.experiment.records import (
    ATTEMPT_REASONS,
    NO_GRASP,
    AttemptKey,
    AttemptRecord,
    Execution,
    Judgement,
    NotExecuted,
    PileEnd,
    Reach,
    ReachEnd,
    grasp_json,
)
from mvp_tasks.experiment.results import ResultsFile, read_results

KEY = AttemptKey(pile=2, pile_seed=99, attempt=3, objects_in_bin=17)
REACH = Reach(viewpoints=12, trajectory=[np.array([0.0, 0.0, 0.5])], end=ReachEnd.COMPLETE)


def _line(record: AttemptRecord, tmp_path) -> dict:
    """The record as ``results.jsonl`` holds it, read back."""
    path = tmp_path / f"results{len(list(tmp_path.iterdir()))}.jsonl"
    with ResultsFile(path) as results:
        results.append(record.to_json())
    (line,) = read_results(path)
    return line


def test_a_no_grasp_record_has_no_execution_fields(tmp_path):
    record = AttemptRecord(KEY, REACH, False, NO_GRASP, 4.2, 0.0, 0.7, 1.1, None, NotExecuted.NOT_EXECUTABLE)
    line = _line(record, tmp_path)
    assert list(line) == ["pile", "pile_seed", "attempt", "objects_in_bin", "viewpoints", "trajectory", "reach",
                          "success", "reason", "sim_time_s", "transport_time_s", "quality", "entropy", "grasp",
                          "detail", "delivered", "escaped", "moved", "wall_time_s", "cpu_time_s"]
    assert line["reason"] == "no_grasp" and line["detail"] == "no grasp the hand can execute"
    assert line["reach"] == "complete" and line["trajectory"] == [[0.0, 0.0, 0.5]]


def test_an_executed_record_lists_the_judgement_then_the_outcome_then_the_execution(tmp_path):
    execution = Execution(source="map", grasp_observations=40, candidate_rank=0, executable=True, opening_m=0.05,
                          wall_margin_m=0.03, raised_m=0.0, phase="release", struck_link=None, struck_fixture=None,
                          peak_fixture_force_n=0.0, held_object="mug_3")
    record = AttemptRecord(KEY, REACH, True, "success", 9.0, 5.0, 0.9, 0.2,
                           grasp_json(np.array([0.01, 0.02, 0.03]), 1.0, 0.04), "",
                           Judgement("mug_3", True, 120, 9), execution, wall_time_s=3.0)
    line = _line(record, tmp_path)
    assert list(line)[7:11] == ["target_object", "grasp_valid", "ground_truth_grasps", "ground_truth_objects"]
    assert list(line)[19:21] == ["source", "grasp_observations"]  # the execution, after the grasp
    assert list(line)[-8:] == ["peak_fixture_force_n", "detail", "held_object", "delivered", "escaped", "moved",
                               "wall_time_s", "cpu_time_s"]
    assert line["grasp"] == {"center_xyz": [0.01, 0.02, 0.03], "angle_rad": 1.0, "width_m": 0.04}
    # unjudged: the target object only
    assert "grasp_valid" not in _line(AttemptRecord(KEY, REACH, True, "success", 9.0, 5.0, 0.9, 0.2, None, "",
                                                    Judgement("mug_3"), execution), tmp_path)


def test_reasons_are_spelled_once_and_checked():
    assert ATTEMPT_REASONS == (*GRASP_REASONS, "no_grasp", "pushed")
    assert PileEnd.NO_GRASP == NO_GRASP
    assert ReachEnd.stopped("joint_limit") == "reach_stopped:joint_limit"
    with pytest.raises(ValueError, match="AttemptRecord.reason must be one of"):
        AttemptRecord(KEY, REACH, False, "nothing", 1.0, 0.0, None, None, None, "")
