"""The arm's numeric parts without a simulator: rotations, differential IK, contacts, outcomes."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from mvp_tasks.arm.contacts import ContactMonitor
from mvp_tasks.arm.kinematics import (
    DifferentialIK,
    interpolate_poses,
    pose_error,
    rotation_exp,
    rotation_log,
    rotation_z,
)
from mvp_tasks.datatypes import GRASP_REASONS, FollowResult, GraspOutcome


@pytest.mark.parametrize("angle", [0.0, 1e-9, 0.4, 2.0, np.pi - 1e-6, np.pi])
def test_rotation_log_inverts_exp(angle):
    rng = np.random.default_rng(1)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    R = rotation_exp(angle * axis)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(rotation_exp(rotation_log(R)), R, atol=1e-6)
    assert np.linalg.norm(rotation_log(R)) == pytest.approx(angle, abs=1e-6)


def test_interpolated_poses_are_a_straight_line_ending_on_the_goal():
    T0, T1 = np.eye(4), np.eye(4)
    T1[:3, :3] = rotation_z(0.5)
    T1[:3, 3] = [0.1, -0.05, 0.2]
    poses = interpolate_poses(T0, T1, max_step_m=0.01, max_step_rad=0.05)
    assert len(poses) == int(np.ceil(np.linalg.norm(T1[:3, 3]) / 0.01))
    np.testing.assert_allclose(poses[-1], T1, atol=1e-12)
    p = np.array([T[:3, 3] for T in poses])
    np.testing.assert_allclose(np.cross(p, T1[:3, 3]), 0.0, atol=1e-12)  # on the line through T0, T1
    assert np.max(np.linalg.norm(np.diff(p, axis=0), axis=1)) <= 0.01 + 1e-12


class _Chain:
    """A 7-joint spatial arm (axes z, y, z, y, z, y, z; 0.3 m links) with SAPIEN's model interface."""

    AXES = "zyzyzyz"

    def _fk(self, q):
        T = np.eye(4)
        for axis, angle in zip(self.AXES, q[:7]):
            c, s = np.cos(angle), np.sin(angle)
            R = rotation_z(angle) if axis == "z" else np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
            step = np.eye(4)
            step[:3, :3] = R
            step[:3, 3] = R @ [0.0, 0.0, 0.3]
            T = T @ step
        return T

    def compute_forward_kinematics(self, q):
        self._T = self._fk(np.asarray(q))

    def get_link_pose(self, index):
        return SimpleNamespace(to_transformation_matrix=lambda: self._T.copy())

    def compute_single_link_local_jacobian(self, q, index, eps=1e-7):
        q = np.asarray(q, dtype=np.float64)
        T = self._fk(q)
        J = np.zeros((6, len(q)))
        for j in range(7):
            dq = q.copy()
            dq[j] += eps
            Td = self._fk(dq)
            J[:3, j] = T[:3, :3].T @ (Td[:3, 3] - T[:3, 3]) / eps
            J[3:, j] = rotation_log(T[:3, :3].T @ Td[:3, :3]) / eps
        return J


def _ik():
    lower, upper = np.full(9, -2.9), np.full(9, 2.9)
    return DifferentialIK(_Chain(), 0, 7, lower, upper, np.eye(4), q_rest=np.full(7, 0.3))


def test_differential_ik_reaches_a_reachable_pose_and_reports_an_unreachable_one():
    ik = _ik()
    q_goal = np.array([0.4, 0.6, -0.3, 0.9, 0.2, 0.5, -0.4, 0.0, 0.0])
    T_goal = ik.forward(q_goal)
    result = ik.solve(T_goal, np.r_[np.full(7, 0.3), 0.0, 0.0], max_iterations=200)
    assert result.converged and result.reason == "ok"
    assert np.linalg.norm(pose_error(T_goal, ik.forward(result.q))) < 2e-3
    far = T_goal.copy()
    far[:3, 3] = [5.0, 0.0, 0.0]
    result = ik.solve(far, q_goal, max_iterations=50)
    assert not result.converged and result.reason in {"no_convergence", "joint_limit"}


def test_ik_path_follows_a_line_continuously():
    ik = _ik()
    q0 = np.array([0.2, 0.5, 0.1, 0.8, 0.0, 0.6, 0.1, 0.0, 0.0])
    T0 = ik.forward(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.05, -0.1]
    path, result = ik.solve_path(interpolate_poses(T0, T1, 0.01, 0.05), q0)
    assert result.converged and len(path) == 13
    assert np.max(np.abs(np.diff(path[:, :7], axis=0))) < 0.1
    np.testing.assert_allclose(ik.forward(path[-1])[:3, 3], T1[:3, 3], atol=2e-4)


class _Body:
    """A contact's body as SAPIEN's: hashable, with ``entity.name``."""

    def __init__(self, name: str) -> None:
        self.entity = SimpleNamespace(name=name)


def _contact(a, b, *impulses):
    bodies = [_Body(n) for n in (a, b)]
    return SimpleNamespace(bodies=bodies, points=[SimpleNamespace(impulse=np.asarray(i, float)) for i in impulses])


def test_contact_monitor_sorts_fixtures_objects_and_fingers():
    monitor = ContactMonitor(["hand", "left", "right", "link7"], "left", "right", ["bin_wall0", "ground"],
                             ["obj0", "obj1"])
    contacts = [
        _contact("hand", "link7", [0, 0, 900.0]),          # the robot touching itself: ignored
        _contact("bin_wall0", "hand", [0.3, 0, 0], [0.2, 0, 0]),
        _contact("left", "obj1", [0, 0.05, 0]),
        _contact("obj1", "right", [0, -0.05, 0]),
        _contact("right", "obj0", [0, 0, 1e-5]),            # within the contact offset only
        _contact("obj0", "bin_wall0", [0, 0, 5.0]),         # not the robot: ignored
    ]
    reading = monitor.read(contacts, dt_s=0.01)
    assert reading.fixture_force_n == pytest.approx(50.0) and reading.fixture_link == "hand"
    assert reading.object_force_n == pytest.approx(5.0)
    assert (reading.object_link, reading.object_index) == ("left", 1)  # the strongest press on an object
    assert monitor.read(contacts[:2], dt_s=0.01).object_index is None
    assert reading.left_objects == {1} and reading.right_objects == {1} and reading.pinched_objects == {1}


def test_outcomes_validate_their_reason_and_derive_success():
    assert GraspOutcome("success", 5.0).success and not GraspOutcome("dropped", 5.0).success
    assert set(GRASP_REASONS) == {"success", "dropped", "missed", "collision", "unreachable", "timeout", "stuck"}
    with pytest.raises(ValueError, match="reason"):
        GraspOutcome("exploded", 1.0)
    assert not FollowResult(False, "joint_limit", np.zeros(3)) and FollowResult(True, "ok", np.zeros(3))
