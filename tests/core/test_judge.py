"""Judging executed grasps against hand-made ground truth, and the per-row diagnostics."""

import math

import numpy as np
import pytest

from mvp_tasks.experiment.judge import match_ground_truth, unmatched_because, wall_margin_m
from mvp_tasks.experiment.metrics import diagnose
from mvp_tasks.perception.train.labels import WorldGrasps


def _truth(centres, angles_deg, widths):
    m = len(centres)
    centres = np.c_[np.asarray(centres, float), np.full(m, 0.02)]
    return WorldGrasps(center_m=centres, surface_z_m=np.full(m, 0.04), angle_rad=np.radians(angles_deg),
                       width_m=np.asarray(widths, float), jaw_length_m=np.full(m, 0.02),
                       fingertip_z_m=np.full(m, 0.015), object_index=np.arange(m),
                       contacts_m=np.zeros((m, 2, 3)))


def test_wall_margin():
    assert wall_margin_m((0.0, 0.0), 0.15) == pytest.approx(0.15)
    assert wall_margin_m((0.14, -0.05, 0.03), 0.15) == pytest.approx(0.01)
    assert wall_margin_m((-0.02, -0.145), 0.15) == pytest.approx(0.005)
    assert wall_margin_m((0.16, 0.0), 0.15) == pytest.approx(-0.01)


def test_match_needs_centre_angle_and_opening():
    truth = _truth([(0.0, 0.0), (0.05, 0.05)], [10.0, 90.0], [0.03, 0.05])
    assert match_ground_truth((0.006, -0.006), math.radians(35), 0.05, truth) == 0   # 8.5 mm, 25 deg
    assert match_ground_truth((0.011, 0.0), math.radians(10), 0.05, truth) is None   # 11 mm off
    assert match_ground_truth((0.0, 0.0), math.radians(45), 0.05, truth) is None     # 35 deg off
    assert match_ground_truth((0.0, 0.0), math.radians(170), 0.05, truth) == 0       # 20 deg across 0 / 180
    assert match_ground_truth((0.0, 0.0), math.radians(10), 0.029, truth) is None    # fingers open too little
    assert match_ground_truth((0.05, 0.052), math.radians(100), 0.06, truth) == 1
    assert match_ground_truth((0.05, 0.052), math.radians(100), 0.045, truth) is None
    assert match_ground_truth((0.0, 0.0), 0.0, 0.08, _truth(np.zeros((0, 2)), [], [])) is None


def test_match_takes_the_nearest_of_several():
    truth = _truth([(0.0, 0.0), (0.004, 0.0), (0.009, 0.0)], [0.0, 0.0, 0.0], [0.02, 0.02, 0.02])
    assert match_ground_truth((0.005, 0.0), 0.0, 0.04, truth) == 1


def test_an_unmatched_grasp_says_which_test_no_ground_truth_grasp_passed():
    truth = _truth([(0.0, 0.0), (0.05, 0.05)], [10.0, 90.0], [0.03, 0.05])  # objects 0 and 1

    def why(xy, angle_deg, opening, target):
        return unmatched_because(xy, math.radians(angle_deg), opening, truth, target)

    assert why((0.006, -0.006), 35, 0.05, 0) is None  # a match: nothing to explain
    assert why((0.1, 0.1), 0, 0.05, None) == "no_object"
    assert why((0.1, 0.1), 0, 0.05, 2) == "object_unlabelled"
    assert why((0.011, 0.0), 10, 0.05, 0) == "offset"
    assert why((0.0, 0.0), 45, 0.05, 0) == "angle"
    assert why((0.0, 0.0), 10, 0.029, 0) == "opening"
    assert why((0.05, 0.05), 90, 0.05, 0) is None  # on object 1's grasp, whatever lies under it


def _record(reason, margin=None, target="obj", valid=None):
    r = {"reason": reason, "success": reason == "success"}
    if margin is not None:
        r.update(wall_margin_m=margin, target_object=target)
    if valid is not None:
        r["grasp_valid"] = valid
    return r


def test_diagnose_counts_reasons_walls_floor_and_validity():
    records = [_record("success", 0.10, valid=True), _record("success", 0.02, valid=True),
               _record("collision", 0.01, target=None, valid=False), _record("collision", 0.08, valid=True),
               _record("missed", 0.03, target=None, valid=False), _record("dropped", 0.12, valid=True),
               _record("no_grasp")]
    d = diagnose(records)
    assert d["reason_share"]["success"] == pytest.approx(2 / 6)   # of executed grasps: no_grasp is none
    assert d["reason_share"]["collision"] == pytest.approx(2 / 6)
    assert d["reason_share"]["timeout"] == 0.0
    assert d["near_wall_share"] == pytest.approx(3 / 6)
    assert d["collision_near_wall"] == pytest.approx(1 / 3)
    assert d["collision_far_from_wall"] == pytest.approx(1 / 3)
    assert d["aimed_at_floor"] == pytest.approx(2 / 6)
    assert d["judged"] == 6
    assert d["grasp_valid"] == pytest.approx(4 / 6)
    assert d["valid_but_failed"] == pytest.approx(2 / 4)   # the collision at 8 cm and the drop
    assert math.isnan(d["executable_valid_but_failed"])   # none says whether it was executable
    assert d["invalid_but_succeeded"] == 0.0   # the two judged invalid both failed
    records.append(_record("success", 0.09, valid=False))
    assert diagnose(records)["invalid_but_succeeded"] == pytest.approx(1 / 3)


def test_diagnose_without_diagnostic_fields_reports_nan():
    d = diagnose([_record("success"), _record("missed")])
    assert d["reason_share"]["missed"] == 0.5
    assert math.isnan(d["grasp_valid"]) and math.isnan(d["collision_near_wall"]) and d["judged"] == 0
    assert math.isnan(d["executable_share"]) and math.isnan(d["executable_success"])


def test_diagnose_splits_success_by_whether_the_hand_could_execute_the_grasp():
    records = [{**_record("success"), "executable": True}, {**_record("missed"), "executable": True},
               {**_record("missed"), "executable": False}, _record("success"), _record("no_grasp")]
    d = diagnose(records)
    assert d["executable_share"] == pytest.approx(2 / 3)  # of the attempts that say
    assert d["executable_success"] == pytest.approx(1 / 2)
    assert math.isnan(diagnose([_record("success")])["executable_share"])


def test_valid_grasps_that_failed_are_also_counted_among_those_executed_as_planned():
    """A valid grasp tried anyway (not executable: raised above the depth it was judged at) that
    fails is a failure of the protocol, not of a grasp the hand executed as judged."""
    records = [{**_record("success", valid=True), "executable": True},
               {**_record("dropped", valid=True), "executable": True},
               {**_record("missed", valid=True), "executable": False},
               {**_record("missed", valid=True), "executable": False},
               {**_record("missed", valid=False), "executable": True}]
    d = diagnose(records)
    assert d["valid_but_failed"] == pytest.approx(3 / 4)
    assert d["executable_valid_but_failed"] == pytest.approx(1 / 2)
