"""The grip figures of a grasp trial (``experiment.grip_trace``) and the trial's draw of grasps."""

from __future__ import annotations

import numpy as np
import pytest

from mvp_tasks.experiment.grasp_trials import draw_trial_grasps, summarize_trials
from mvp_tasks.experiment.grip_trace import (
    grip_summary,
    lost_step,
    relative_motion,
    tcp_acceleration,
)


def _pose(xyz, yaw_deg=0.0) -> np.ndarray:
    a = np.radians(yaw_deg)
    T = np.eye(4)
    T[:3, :3] = [[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]
    T[:3, 3] = xyz
    return T


def _trace(n=40, dt=0.01, lose_at=None, slip_per_step=0.0, turn_per_step=0.0):
    """A hand rising at 1 m/s^2 from rest, the object riding in it, slipping and turning steadily,
    let go by both fingers from ``lose_at`` on."""
    t = np.arange(n) * dt
    z = 0.5 * 1.0 * t ** 2
    tcp = np.stack([_pose([0.0, 0.0, zk]) for zk in z])
    obj = np.stack([_pose([slip_per_step * k, 0.0, zk - 0.01], turn_per_step * k) for k, zk in enumerate(z)])
    contacts = np.zeros((n, 2, 4))
    contacts[:, :, 0], contacts[:, :, 1], contacts[:, :, 2], contacts[:, :, 3] = 2, 10.0, 0.008, 0.0095
    if lose_at is not None:
        contacts[lose_at:, 1, :2] = 0
    return {"t_s": t, "phase": np.array(["descent"] * 10 + ["lift"] * (n - 10)), "tcp": tcp, "obj": obj,
            "contacts": contacts}


def test_relative_motion_measures_the_object_in_the_hands_frame():
    trace = _trace(slip_per_step=0.001, turn_per_step=2.0)
    shift, turn = relative_motion(trace["tcp"], trace["obj"], start=10)
    assert shift[10] == pytest.approx(0.0) and turn[10] == pytest.approx(0.0, abs=1e-6)
    assert shift[30] == pytest.approx(0.020, abs=1e-9)  # 20 steps of 1 mm; the hand's rise does not count
    assert turn[30] == pytest.approx(40.0, abs=1e-6)


def test_tcp_acceleration_recovers_a_constant_acceleration():
    trace = _trace()
    accel = tcp_acceleration(trace["t_s"], trace["tcp"])
    assert accel[5:-5] == pytest.approx(1.0, rel=1e-6)
    assert accel[0] == 0.0 and accel[-1] == 0.0


def test_lost_step_is_the_first_step_of_a_run_without_both_fingers():
    contacts = _trace(lose_at=25)["contacts"]
    assert lost_step(contacts, start=10) == 25
    flicker = contacts.copy()
    flicker[25:, 1, 0] = 2
    flicker[15:18, 1, 0] = 0  # three steps off, under LOST_AFTER_STEPS: still held
    assert lost_step(flicker, start=10) is None


def test_grip_summary_of_a_grip_lost_in_the_lift():
    summary = grip_summary(_trace(lose_at=25, slip_per_step=0.001, turn_per_step=1.0), closed_step=10)
    assert summary["at_close"] == {"contacts": [2, 2], "force_n": [10.0, 10.0], "depth_span_m": [0.008, 0.0095]}
    assert summary["lost_after_s"] == pytest.approx(0.15)
    assert summary["lost_in"] == "lift"
    assert summary["slip_m"] == pytest.approx(0.014)  # the step before the loss
    assert summary["turn_deg"] == pytest.approx(14.0)
    assert summary["accel_at_loss_mps2"] == pytest.approx(1.0, abs=0.01)


def test_grip_summary_of_a_grip_that_held():
    summary = grip_summary(_trace(), closed_step=10)
    assert summary["lost_after_s"] is None and summary["lost_in"] is None
    assert summary["slip_m"] == 0.0 and summary["turn_deg"] == 0.0


def test_draw_trial_grasps_takes_up_to_n_per_object_without_repeats():
    objects = np.array([3, 3, 3, 0, 5, 5, 3])
    picks = draw_trial_grasps(objects, 2, np.random.default_rng(0))
    assert objects[picks].tolist() == [0, 3, 3, 5, 5]
    assert len(set(picks.tolist())) == len(picks)
    again = draw_trial_grasps(objects, 2, np.random.default_rng(0))
    assert picks.tolist() == again.tolist()


def test_summarize_trials_counts_outcomes_and_losses():
    base = {"executable": True, "held": "a", "success": True, "reason": "success", "kind": "box",
            "lost_in": "lower", "slip_m": 0.0, "turn_deg": 1.0, "pushed_before_close_m": 0.0}
    records = [base, {**base, "success": False, "reason": "dropped", "lost_in": "lift", "slip_m": 0.01,
                      "turn_deg": 20.0, "executable": False},
               {**base, "success": False, "reason": "missed", "held": None, "kind": "mug", "pushed_before_close_m": 0.02}]
    summary = summarize_trials(records)
    assert summary["trials"] == 3 and summary["success"] == 1
    assert summary["executable"] == 2 and summary["executable_success"] == 1
    assert summary["per_kind"] == {"box": [1, 2], "mug": [0, 1]}
    assert summary["lost_in"] == {"lift": 1}
    assert summary["lost_turn_deg_median"] == 20.0
    assert summary["missed_pushed_m_median"] == 0.02
