"""GG-CNN targets from grasp rectangles, rectangle IoU, peak detection, IoU-accuracy."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mvp_tasks.perception.train.targets import (
    GRASP_OUTCOMES,
    GraspRect,
    angle_difference_rad,
    classify_grasp,
    detect_grasps,
    draw_targets,
    finger_axis,
    grasp_matches,
    iou_accuracy,
    rect_iou,
)


def test_finger_axis_convention():
    # angle 0: along +col; angle pi/2: towards -row (up, as displayed)
    np.testing.assert_allclose(finger_axis(0.0), (0.0, 1.0), atol=1e-12)
    np.testing.assert_allclose(finger_axis(np.pi / 2), (-1.0, 0.0), atol=1e-12)


def test_corners_of_an_axis_aligned_grasp():
    c = GraspRect(50, 40, 0.0, width_px=30, length_px=10).corners()
    assert set(map(tuple, c.round(9))) == {(45, 25), (45, 55), (55, 25), (55, 55)}


def test_targets_fill_centre_third_of_an_axis_aligned_grasp():
    # opening 30 px along the columns (angle 0), jaws 10 px along the rows
    t = draw_targets(np.array([[50, 40, 0.0, 30, 10]]), (100, 100))
    rows, cols = np.nonzero(t.quality)
    assert (rows.min(), rows.max()) == (45, 55)  # full jaw length: |dr| <= 5
    assert (cols.min(), cols.max()) == (35, 45)  # centre third of the width: |dc| <= 5
    assert t.quality.sum() == 11 * 11
    assert np.all(t.cos2phi[t.quality == 1] == 1) and np.all(t.sin2phi == 0)
    np.testing.assert_allclose(t.width[t.quality == 1], 30 / 150)
    assert np.all(t.width[t.quality == 0] == 0) and t.stack().shape == (4, 100, 100)


def test_targets_of_a_rotated_grasp_and_overlap_order():
    phi = np.pi / 2  # finger axis along the rows
    t = draw_targets(np.array([[50, 50, phi, 60, 6], [50, 50, 0.0, 12, 4]]), (100, 100))
    rows, cols = np.nonzero(t.quality)
    assert (rows.min(), rows.max()) == (40, 60) and (cols.min(), cols.max()) == (47, 53)
    # the second grasp was drawn last and wins where they overlap
    assert t.cos2phi[50, 50] == pytest.approx(1.0) and t.cos2phi[40, 50] == pytest.approx(-1.0)
    assert t.width[50, 50] == pytest.approx(12 / 150)
    # a 45-degree grasp: sin 2phi = 1
    t45 = draw_targets(np.array([[20, 20, np.pi / 4, 30, 30]]), (40, 40))
    np.testing.assert_allclose(t45.sin2phi[20, 20], 1.0, atol=1e-7)


def test_targets_clip_wide_grasps_and_ignore_grasps_off_the_image():
    t = draw_targets(np.array([[10, 10, 0.0, 300, 5], [-50, -50, 0.0, 10, 10]]), (30, 30))
    assert t.width.max() == 1.0
    assert t.quality.sum() == 5 * 30  # rows 8-12, every column; the second grasp draws nothing


def test_iou_of_hand_made_rectangles():
    a = GraspRect(0, 0, 0.0, 20, 10)
    assert rect_iou(a, a) == pytest.approx(1.0)
    # shifted by half the width along the finger axis: overlap 10 x 10, union 300
    assert rect_iou(a, GraspRect(0, 10, 0.0, 20, 10)) == pytest.approx(100 / 300)
    assert rect_iou(a, GraspRect(0, 30, 0.0, 20, 10)) == 0.0
    # a square turned by 90 degrees is the same square
    sq = GraspRect(5, 5, 0.3, 10, 10)
    assert rect_iou(sq, GraspRect(5, 5, 0.3 + np.pi / 2, 10, 10)) == pytest.approx(1.0)
    # a 20 x 10 rectangle against itself rotated 90 degrees: the 10 x 10 core
    assert rect_iou(a, GraspRect(0, 0, np.pi / 2, 20, 10)) == pytest.approx(100 / 300)
    # a square against itself rotated 45 degrees: octagon area 2 (sqrt 2 - 1) s^2
    s = 10.0
    inter = 2 * (np.sqrt(2) - 1) * s * s
    assert rect_iou(GraspRect(0, 0, 0, s, s), GraspRect(0, 0, np.pi / 4, s, s)) == pytest.approx(
        inter / (2 * s * s - inter))
    assert rect_iou(a, GraspRect(0, 0, 0.0, 0.0, 10)) == 0.0


def test_angle_difference_wraps_at_pi():
    assert angle_difference_rad(np.deg2rad(5), np.deg2rad(175)) == pytest.approx(np.deg2rad(10))
    assert angle_difference_rad(0.0, np.pi / 2) == pytest.approx(np.pi / 2)


def test_grasp_matches_needs_both_iou_and_angle():
    label = GraspRect(50, 50, np.deg2rad(10), 40, 20)
    assert grasp_matches(GraspRect(52, 50, np.deg2rad(35), 40, 20), [label])
    assert not grasp_matches(GraspRect(50, 50, np.deg2rad(45), 40, 20), [label])  # 35 degrees off
    assert not grasp_matches(GraspRect(50, 90, np.deg2rad(10), 40, 20), [label])  # no overlap
    assert grasp_matches(GraspRect(50, 50, np.deg2rad(175), 40, 20), [label])  # 15 degrees mod pi
    assert not grasp_matches(label, [])


def test_grasp_matches_can_score_with_the_labels_jaw():
    label = GraspRect(50, 50, 0.0, 40, 20)
    flat = GraspRect(50, 50, 0.0, 40, 4)  # right place, angle and width; a 4 px jaw
    assert rect_iou(flat, label) == pytest.approx(0.2)
    assert not grasp_matches(flat, [label])
    assert grasp_matches(flat, [label], jaw="label")
    assert not grasp_matches(GraspRect(50, 50, np.deg2rad(40), 40, 4), [label], jaw="label")
    with pytest.raises(ValueError, match=r"jaw must be one of \['predicted', 'label'\], got 'gripper'"):
        grasp_matches(flat, [label], jaw="gripper")


def test_only_the_labels_own_jaw_lets_a_perfect_prediction_score_iou_one():
    # a 2 cm wide object grasped with the Panda's 2 cm jaw, seen from ~0.4 m: 22 x 22 px
    label = GraspRect(50, 50, 0.3, 22, 22)
    authors = GraspRect(50, 50, 0.3, 22, 11)  # detect_grasps' jaw: width / 2
    assert rect_iou(authors, label) == pytest.approx(0.5)
    assert rect_iou(replace(authors, length_px=label.length_px), label) == pytest.approx(1.0)


def test_classify_grasp_says_why_a_grasp_misses():
    label = GraspRect(50, 50, np.deg2rad(10), 40, 20)
    assert classify_grasp(GraspRect(52, 50, np.deg2rad(35), 40, 20), [label]) == "hit"
    # right angle, but shifted along the finger axis: overlapping, IoU ~0.2 (<= 0.25)
    shifted = GraspRect(50 - 27 * np.sin(np.deg2rad(10)), 50 + 27 * np.cos(np.deg2rad(10)), np.deg2rad(10), 40, 20)
    assert 0.0 < rect_iou(shifted, label) <= 0.25
    assert classify_grasp(shifted, [label]) == "poor_overlap"
    assert classify_grasp(GraspRect(50, 50, np.deg2rad(80), 40, 20), [label]) == "wrong_angle"
    assert classify_grasp(GraspRect(50, 95, np.deg2rad(10), 40, 20), [label]) == "off_label"
    assert classify_grasp(label, []) == "off_label"
    # the best label decides: a wrong-angle label does not hide a matching one
    assert classify_grasp(label, [GraspRect(50, 50, np.deg2rad(90), 40, 20), label]) == "hit"
    assert set(GRASP_OUTCOMES) == {"hit", "poor_overlap", "wrong_angle", "off_label"}


def test_detect_grasps_returns_the_quality_peaks():
    q = np.zeros((100, 100), np.float32)
    q[40, 60], q[70, 30], q[5, 5] = 0.9, 0.6, 1.0  # the last is too close to the border
    q[41, 61] = 0.5  # within the first peak's window: not a separate peak
    angle = np.full_like(q, 0.7)
    width = np.full_like(q, 24.0)
    found = detect_grasps(q, angle, width, num_peaks=3)
    assert [(g.center_row, g.center_col) for g in found] == [(40, 60), (70, 30)]
    assert found[0].angle_rad == pytest.approx(0.7) and found[0].length_px == 12.0
    assert detect_grasps(q * 0.1, angle, width) == []  # below the 0.2 threshold
    plateau = np.zeros_like(q)
    plateau[50:53, 50:53] = 0.5
    assert len(detect_grasps(plateau, angle, width, num_peaks=5)) == 1
    whole = detect_grasps(q, angle, width, num_peaks=3, border_px=0)  # peaks up to the border
    assert [(g.center_row, g.center_col) for g in whole] == [(5, 5), (40, 60), (70, 30)]
    assert [(g.center_row, g.center_col) for g in detect_grasps(q, angle, width, num_peaks=3, border_px=6)] \
        == [(40, 60), (70, 30)]


def test_iou_accuracy_counts_images_with_a_matching_top_grasp():
    label = GraspRect(50, 50, 0.0, 40, 20)
    preds = [[GraspRect(50, 50, 0.1, 40, 20)], [GraspRect(50, 50, 1.2, 40, 20)], []]
    assert iou_accuracy(preds, [[label]] * 3) == pytest.approx(1 / 3)
    with pytest.raises(ValueError, match="2 predictions for 3 images"):
        iou_accuracy(preds[:2], [[label]] * 3)
