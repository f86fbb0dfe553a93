"""Grasp labels from geometry (mvp_tasks.perception.train.labels) on hand-made scenes: no simulator."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from mvp_tasks.arm.clearance import HandShape, choose_executable
from mvp_tasks.datatypes import ExecutionRule
from mvp_tasks.interfaces import Grasp
from mvp_tasks.perception.train.labels import LabelConfig, WorldGrasps, _height_field, label_pile
from mvp_tasks.perception.train.projection import ImageGrasps, project_grasps, visible
from mvp_tasks.perception.train.solids import (
    BinSpec,
    make_solid,
    pose_matrix,
    ray_exit,
    scene_height_map,
)
from mvp_tasks.perception.train.targets import finger_axis

BIN = BinSpec(inner_m=0.30, wall_height_m=0.05)


def _box(extents):
    return [trimesh.creation.box(extents=extents)]


def _pose(x, y, z, yaw_rad=0.0):
    return [x, y, z, np.cos(yaw_rad / 2), 0.0, 0.0, np.sin(yaw_rad / 2)]


def _label(objects, seed=0, **config):
    parts = [o[0] for o in objects]
    poses = np.array([o[1] for o in objects], dtype=np.float64)
    return label_pile(parts, poses, np.random.default_rng(seed), LabelConfig(**config), BIN)


def _axial_deg(angle_rad, reference_deg):
    """Smallest difference (deg) between grasp angles, equal modulo 180."""
    return np.abs((np.rad2deg(angle_rad) - reference_deg + 90.0) % 180.0 - 90.0)


@pytest.mark.parametrize("yaw_deg", [0.0, 30.0, 125.0])
def test_box_on_the_floor_is_grasped_across_its_short_side(yaw_deg):
    # 5 cm across (box x), 12 cm long (too long for the 8 cm opening), 4 cm tall
    grasps = _label([(_box((0.05, 0.12, 0.04)), _pose(0.01, -0.02, 0.02, np.deg2rad(yaw_deg)))])
    assert len(grasps) >= 10
    np.testing.assert_allclose(grasps.width_m, 0.05, atol=1e-6)
    assert np.all(_axial_deg(grasps.angle_rad, yaw_deg) < 1e-3)
    # centres on the box's mid-line, spread along its length, its top seen at 4 cm
    yaw = np.deg2rad(yaw_deg)
    local = grasps.center_m[:, :2] - [0.01, -0.02]
    across = local @ [np.cos(yaw), np.sin(yaw)]
    along = local @ [-np.sin(yaw), np.cos(yaw)]
    np.testing.assert_allclose(across, 0.0, atol=1e-6)
    assert along.min() < -0.04 and along.max() > 0.04 and np.all(np.abs(along) <= 0.06)
    np.testing.assert_allclose(grasps.surface_z_m, 0.04, atol=1e-6)
    # the fingertips go where the pick loop sends them: the TCP 1 cm below the top, 9.5 mm above
    # them, raised (to clear the box itself) no higher than 1.5 cm below the top
    assert np.all(grasps.fingertip_z_m >= 0.04 - 0.01 - 0.0095 - 1e-6)
    assert np.all(grasps.fingertip_z_m <= 0.04 - 0.015 + 1e-6)
    np.testing.assert_allclose(grasps.jaw_length_m, 0.02)


def test_a_lying_cylinder_is_grasped_where_the_fingertips_reach_not_at_its_equator():
    """A 5 cm cylinder lying along y: its most antipodal pairs are at its equator, 2.5 cm up, but
    the fingertips reach only to 3.05 cm (the TCP 1 cm below the 5 cm top, the tips 9.5 mm below
    it), so the labels are the pairs above that, narrower than the diameter (their normals within
    the friction cone: up to 2.5 sin(atan 0.5) = 1.12 cm above the axis), found by the horizontal
    ray (along the normal, every ray through the axis crosses the equator)."""
    radius, lying = 0.025, [np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0]  # 90 deg about x
    cylinder = [trimesh.creation.cylinder(radius=radius, height=0.07, sections=64)]
    labels = _label([(cylinder, [0.0, 0.0, radius, *lying])])
    grasps = labels.take(np.flatnonzero(_axial_deg(labels.angle_rad, 0.0) < 5.0))  # across it, not end to end
    assert len(grasps) >= 5
    contact_z = grasps.contacts_m[:, :, 2]
    assert np.all(contact_z >= grasps.fingertip_z_m[:, None])
    assert np.all(contact_z.min(axis=1) > radius + 0.005)  # none at the equator
    assert np.all(grasps.width_m < 2 * radius - 0.001)
    assert np.all(contact_z <= radius + radius * np.sin(np.arctan(0.5)) + 1e-3)


def test_box_too_wide_both_ways_gives_no_grasp():
    assert len(_label([(_box((0.09, 0.10, 0.04)), _pose(0.0, 0.0, 0.02, 0.3))])) == 0


def test_two_parts_forming_one_wide_box_are_not_grasped_across_their_interface():
    # two 4.5 x 12 cm halves side by side: one 9 cm wide block. Treated part by part, the
    # interface would offer 4.5 cm "grasps"; the union has none.
    halves = [trimesh.creation.box(extents=(0.045, 0.12, 0.04), transform=trimesh.transformations.
                                   translation_matrix((dx, 0.0, 0.0))) for dx in (-0.0225, 0.0225)]
    assert len(_label([(halves, _pose(0.0, 0.0, 0.02))])) == 0


def test_union_ray_exit_crosses_the_parts():
    halves = [trimesh.creation.box(extents=(0.045, 0.12, 0.04), transform=trimesh.transformations.
                                   translation_matrix((dx, 0.0, 0.0))) for dx in (-0.0225, 0.0225)]
    solid = make_solid(halves, pose_matrix(_pose(0.0, 0.0, 0.02)))
    t, normal = ray_exit(solid, np.array([[-0.045, 0.0, 0.02]]), np.array([[1.0, 0.0, 0.0]]))
    np.testing.assert_allclose(t, [0.09], atol=1e-9)
    np.testing.assert_allclose(normal, [[1.0, 0.0, 0.0]], atol=1e-9)


def test_box_flush_against_a_wall_has_no_finger_in_the_wall():
    # 5 cm across x, touching the wall at x = +0.15: a finger beyond it would be in the wall
    long_box = _box((0.05, 0.12, 0.04))
    assert len(_label([(long_box, _pose(0.15 - 0.025, 0.0, 0.02))])) == 0
    # 5 x 6 cm: grasps along the wall (across y) stay, none across x
    short_box = _box((0.05, 0.06, 0.04))
    grasps = _label([(short_box, _pose(0.15 - 0.025, 0.0, 0.02))])
    assert len(grasps) > 0
    assert np.all(_axial_deg(grasps.angle_rad, 90.0) < 1e-3)
    np.testing.assert_allclose(grasps.width_m, 0.06, atol=1e-6)
    # the same box in the open is graspable both ways
    free = _label([(short_box, _pose(0.0, 0.0, 0.02))])
    assert np.any(_axial_deg(free.angle_rad, 0.0) < 1e-3)


def test_neighbour_closer_than_a_finger_blocks_that_side():
    # the Panda's fingers, fully open, reach from 4 to 6.6 cm out of the grasp centre: a tall block
    # 5 mm from the box's +x face leaves no room for a finger there
    box = (_box((0.05, 0.12, 0.04)), _pose(0.0, 0.0, 0.02))
    wall = (_box((0.02, 0.12, 0.06)), _pose(0.025 + 0.005 + 0.01, 0.0, 0.03))
    grasps = _label([box, wall])
    assert not np.any((grasps.object_index == 0) & (_axial_deg(grasps.angle_rad, 0.0) < 1e-3))
    # 5 cm away, there is room
    far_wall = (_box((0.02, 0.12, 0.06)), _pose(0.025 + 0.05 + 0.01, 0.0, 0.03))
    grasps = _label([box, far_wall])
    assert np.any((grasps.object_index == 0) & (_axial_deg(grasps.angle_rad, 0.0) < 1e-3))


def test_a_tall_neighbour_under_the_palm_blocks_the_grasps_across_it():
    # the palm is 20 cm along the finger axis, 3.7 cm above the TCP: a 12 cm block 9 cm along +x
    # (beyond the fingers' reach) is under it for grasps across x, not for grasps across y
    box = (_box((0.05, 0.06, 0.04)), _pose(0.0, 0.0, 0.02))
    tower = (_box((0.02, 0.06, 0.12)), _pose(0.09, 0.0, 0.06))
    alone, beside = _label([box]), _label([box, tower])
    assert np.any(_axial_deg(alone.angle_rad, 0.0) < 1e-3) and np.any(_axial_deg(alone.angle_rad, 90.0) < 1e-3)
    mine = beside.object_index == 0
    assert not np.any(mine & (_axial_deg(beside.angle_rad, 0.0) < 1e-3))
    assert np.any(mine & (_axial_deg(beside.angle_rad, 90.0) < 1e-3))


def test_every_label_is_a_grasp_the_pick_loop_would_execute():
    """The labels' rule is the pick loop's: each label, handed to ``choose_executable`` over the
    scene's surface as the grid map holds it (letting the hand press ``surface_give_m`` into it),
    is executable, and its fingertips go where the label says."""
    scene = [(_box((0.05, 0.06, 0.04)), _pose(0.0, 0.0, 0.02, 0.3)),
             (_box((0.03, 0.10, 0.07)), _pose(0.075, 0.02, 0.035, -0.2)),
             (_box((0.04, 0.04, 0.02)), _pose(-0.03, -0.07, 0.01))]
    grasps = _label(scene)
    assert len(np.unique(grasps.object_index)) == 3
    parts = [o[0] for o in scene]
    solids = [make_solid(p, pose_matrix(q)) for p, q in zip(parts, [o[1] for o in scene])]
    config = LabelConfig()
    field = _height_field(scene_height_map(solids, BIN, config.height_map_cell_m), BIN, config.clearance_cell_m)
    hand, rule = HandShape.load(), ExecutionRule(surface_clearance_m=-config.surface_give_m)
    for k in range(len(grasps)):
        grasp = Grasp(grasps.surface_point_m[k], float(grasps.angle_rad[k]), float(grasps.width_m[k]), quality=1.0)
        choice = choose_executable([grasp], hand, field, rule)
        assert choice.executable
        tcp_z = choice.tcp_xyz[2] + choice.raised_m
        assert tcp_z + hand.fingertip_dz == pytest.approx(grasps.fingertip_z_m[k], abs=1e-12)
    # without the give, and with the fingers opened to the width and no wider (the authors'
    # opening), some of them would not be (the fingers come down on the edges' straddling cells)
    strict = [choose_executable([Grasp(grasps.surface_point_m[k], float(grasps.angle_rad[k]),
                                       float(grasps.width_m[k]), quality=1.0)], hand, field,
                                ExecutionRule(width_margin_m=0.0, opening_fallback="none")).executable
              for k in range(len(grasps))]
    assert not all(strict)


def test_a_rule_that_already_gives_is_not_given_twice():
    """``arm.surface_give_m`` up to the labels' own give leaves the labels as they are; a larger
    one lets the labels' hand press as far as the pick loop's does."""
    scene = [(_box((0.05, 0.06, 0.04)), _pose(0.0, 0.0, 0.02, 0.3)),
             (_box((0.03, 0.10, 0.07)), _pose(0.075, 0.02, 0.035, -0.2))]
    parts, poses = [o[0] for o in scene], np.array([o[1] for o in scene])

    def labels(rule):
        return label_pile(parts, poses, np.random.default_rng(0), LabelConfig(), BIN, rule=rule)

    plain, same = labels(ExecutionRule()), labels(ExecutionRule(surface_clearance_m=-LabelConfig().surface_give_m))
    np.testing.assert_array_equal(plain.center_m, same.center_m)
    assert len(labels(ExecutionRule(surface_clearance_m=-0.03))) > len(plain)


def test_the_labels_open_the_fingers_as_far_as_the_rule_does():
    """The widest labelled grasp follows ``ExecutionRule.max_opening_m`` (the arm's), less the
    fingers' clearance a side: one opening for the labels and the pick loop."""
    box = [(_box((0.03, 0.046, 0.04)), _pose(0.0, 0.0, 0.02, 0.3))]  # 3 cm across, 4.6 cm along
    parts, poses = [o[0] for o in box], np.array([o[1] for o in box])

    def widths(rule):
        return label_pile(parts, poses, np.random.default_rng(0), LabelConfig(), BIN, rule=rule).width_m

    wide, narrow = widths(ExecutionRule()), widths(ExecutionRule(max_opening_m=0.05))
    assert wide.max() > 0.045  # along the box: within 8 cm less 4 mm a side
    assert narrow.max() <= 0.05 - 2 * LabelConfig().finger_clearance_m  # not within 5 cm less 4 mm a side
    assert np.any(narrow < 0.035)  # the 3 cm grasps stay


def test_object_lying_on_top_blocks_the_grasps_under_it():
    box = (_box((0.05, 0.12, 0.04)), _pose(0.0, 0.0, 0.02))
    plate = (_box((0.12, 0.03, 0.01)), _pose(0.0, 0.0, 0.045))  # across the box's middle
    under = _label([box, plate])
    along = under.center_m[under.object_index == 0, 1]
    assert len(along) > 0 and np.all(np.abs(along) > 0.015 - 1e-9)


def test_labels_are_seeded():
    scene = [(_box((0.05, 0.07, 0.04)), _pose(0.02, 0.0, 0.02, 0.4))]
    a, b = _label(scene, seed=3), _label(scene, seed=3)
    np.testing.assert_array_equal(a.center_m, b.center_m)
    np.testing.assert_array_equal(a.angle_rad, b.angle_rad)


def _grasps(xyz_top, angle_rad, width_m, jaw_m=0.02) -> WorldGrasps:
    n = 1
    centre = np.array([[xyz_top[0], xyz_top[1], xyz_top[2] - 0.02]])
    return WorldGrasps(center_m=centre, surface_z_m=np.array([xyz_top[2]]), angle_rad=np.array([angle_rad]),
                       width_m=np.array([width_m]), jaw_length_m=np.array([jaw_m]),
                       fingertip_z_m=np.array([0.005]), object_index=np.zeros(n, np.int64),
                       contacts_m=np.zeros((n, 2, 3)))


def _down_camera(height_m, yaw_rad=0.0):
    """Camera over the origin looking down; at yaw 0 image +col = world +x, +row = world -y."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    T = np.eye(4)
    T[:3, 0] = [c, s, 0.0]      # optical x (image right)
    T[:3, 1] = [s, -c, 0.0]     # optical y (image down)
    T[:3, 2] = [0.0, 0.0, -1.0]  # optical z (forward)
    T[:3, 3] = [0.0, 0.0, height_m]
    return T


K = np.array([[433.0, 0.0, 320.0], [0.0, 433.0, 240.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize(("yaw_deg", "world_deg", "image_deg"), [(0, 0, 0), (0, 30, 30), (0, 90, 90),
                                                                 (90, 30, 120), (-40, 10, 50)])
def test_projection_of_a_known_grasp(yaw_deg, world_deg, image_deg):
    top = (0.05, 0.02, 0.04)
    g = _grasps(top, np.deg2rad(world_deg), 0.05)
    cam = _down_camera(0.5, np.deg2rad(yaw_deg))
    image = project_grasps(g, K, cam, crop_row0=90, crop_col0=170, crop_size=300)
    assert len(image.rows) == 1
    depth = 0.5 - 0.04
    # the top point in the camera frame: x = p . optical x, y = p . optical y
    x = np.dot(top[:2], cam[:2, 0])
    y = np.dot(top[:2], cam[:2, 1])
    row, col, angle, width_px, length_px = image.rows[0]
    assert row == pytest.approx(K[1, 1] * y / depth + 240 - 90, abs=1e-6)
    assert col == pytest.approx(K[0, 0] * x / depth + 320 - 170, abs=1e-6)
    assert _axial_deg(angle, image_deg) < 1e-6
    assert 0.0 <= angle < np.pi
    assert width_px == pytest.approx(433.0 * 0.05 / depth, rel=1e-9)
    assert length_px == pytest.approx(433.0 * 0.02 / depth, rel=1e-9)
    assert image.depth_m[0] == pytest.approx(depth)
    # the targets module's finger axis (d_row, d_col) points along the projected fingers
    d_row, d_col = finger_axis(angle)
    u = np.array([np.cos(np.deg2rad(world_deg)), np.sin(np.deg2rad(world_deg))])
    expected = np.array([np.dot(u, cam[:2, 1]), np.dot(u, cam[:2, 0])])  # (row, col) direction
    assert abs(abs(np.dot([d_row, d_col], expected)) - 1.0) < 1e-9


def test_projection_keeps_only_centres_in_the_crop():
    g = _grasps((0.20, 0.0, 0.04), 0.0, 0.05)  # 0.2 m off axis at 0.46 m: col 508 > 470
    assert len(project_grasps(g, K, _down_camera(0.5), 90, 170, 300).rows) == 0


def test_occluded_or_unseen_centres_are_not_visible():
    g = _grasps((0.0, 0.0, 0.04), 0.0, 0.05)
    image = project_grasps(g, K, _down_camera(0.5), 90, 170, 300)
    depth = np.full((480, 640), 0.46, np.float32)
    assert visible(image, depth).tolist() == [True]
    occluder = depth.copy()
    occluder[230:250, 310:330] = 0.40  # something 6 cm above the object's top
    assert visible(image, occluder).tolist() == [False]
    holes = depth.copy()
    holes[230:250, 310:330] = np.nan
    assert visible(image, holes).tolist() == [False]
    assert visible(image.take(np.zeros(1, bool)), depth).shape == (0,)
    assert isinstance(image, ImageGrasps)


def test_bad_config_is_named():
    with pytest.raises(ValueError, match="friction_coefficient"):
        LabelConfig(friction_coefficient=0.0)
    with pytest.raises(ValueError, match="max_axis_tilt_deg"):
        LabelConfig(max_axis_tilt_deg=95.0)
