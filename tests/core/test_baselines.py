"""The baselines (mvp_tasks.planning.baselines: single view, no exploration, the fixed spiral),
and what every policy's reach shares: unit speed, the end at z_min."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reach_simulation import START, STEP_M, _reach

from mvp_tasks.interfaces import ViewpointPolicy
from mvp_tasks.mapping.grid_map import GridMap, GridSpec
from mvp_tasks.planning.baselines import FixedSpiralPolicy, NoExplorationPolicy, SingleViewPolicy
from mvp_tasks.planning.mvp import MVPPolicy

# ------------------------------------------------------------------------ every policy
POLICIES = {
    "mvp_gamma_0": lambda: MVPPolicy(gamma=0.0),
    "mvp_gamma_0.1": lambda: MVPPolicy(gamma=0.1),
    "mvp_gamma_0.7": lambda: MVPPolicy(gamma=0.7),
    "no_exploration": NoExplorationPolicy,
    "fixed_25": lambda: FixedSpiralPolicy(25),
    "fixed_50": lambda: FixedSpiralPolicy(50),
    "single_view": SingleViewPolicy,
}


@pytest.mark.parametrize("name", list(POLICIES))
def test_every_step_is_unit_speed_and_the_reach_ends_at_z_min(name):
    policy = POLICIES[name]()
    assert isinstance(policy, ViewpointPolicy)
    grid = GridMap(GridSpec())
    positions, velocities, views = _reach(policy, grid)
    np.testing.assert_allclose(np.linalg.norm(velocities, axis=1), 1.0, rtol=0, atol=1e-12)
    assert np.all(velocities[:, 2] < 0)  # always descending
    assert views == policy.viewpoints >= 1
    if name == "single_view":
        assert len(velocities) == 0 and views == 1
    else:
        assert positions[-1, 2] == pytest.approx(0.2, abs=0.5 * STEP_M)
        assert np.all(positions[:, 2] > 0.2 - STEP_M)
    if name.startswith(("mvp", "no_exploration")):
        assert views == len(positions)  # one view per control step
    policy.reset(START)
    assert policy.viewpoints == 0


@pytest.mark.parametrize("n_views", [1, 2, 25, 50, 52])
def test_spiral_takes_exactly_n_views_and_ends_at_z_min(n_views):
    policy = FixedSpiralPolicy(n_views)
    positions, velocities, views = _reach(policy, GridMap(GridSpec()))
    layout = policy.layout
    assert views == policy.viewpoints == n_views
    assert len(velocities) == layout.steps == 51
    assert positions[-1, 2] == pytest.approx(0.2, abs=1e-12)
    np.testing.assert_allclose(positions[-1, :2], layout.waypoints_xy[-1], atol=1e-3)
    # A constant vertical share; the horizontal radius grows to ~radius_m over one turn.
    np.testing.assert_allclose(velocities[:, 2], velocities[0, 2], atol=1e-12)
    assert np.hypot(*positions[-1, :2]) == pytest.approx(0.12, rel=0.05)
    angle = np.unwrap(np.arctan2(positions[1:, 1], positions[1:, 0]))  # from theta = 0 at the start
    assert 0 < angle[0] < 1.0 and np.all(np.diff(angle) > 0)
    assert angle[-1] == pytest.approx(2 * math.pi, abs=0.01)  # one turn


def test_spiral_views_are_evenly_spaced_and_never_repeated():
    policy = FixedSpiralPolicy(25)
    policy.reset(START)
    layout = policy.layout
    steps = np.diff(layout.view_steps)
    assert layout.view_steps[0] == 0 and layout.view_steps[-1] == layout.steps
    assert set(steps) <= {2, 3} and len(set(layout.view_steps)) == 25
    assert policy.wants_observation(START) is True
    assert policy.wants_observation(START) is False  # same position: not again
    assert policy.viewpoints == 1


def test_spiral_is_laid_out_from_the_start_position():
    policy = FixedSpiralPolicy(25)
    start = np.array([0.03, -0.02, 0.45])
    positions, _, views = _reach(policy, GridMap(GridSpec()), start=start)
    assert views == 25
    np.testing.assert_allclose(policy.layout.waypoints_xy[0], start[:2])
    assert positions[-1, 2] == pytest.approx(0.2, abs=1e-12)


def test_spiral_raises_when_the_path_is_too_short():
    with pytest.raises(ValueError, match=r"controller.n_views=53 does not fit.*at most 52 views"):
        FixedSpiralPolicy(53)
    policy = FixedSpiralPolicy(50)
    with pytest.raises(ValueError, match="n_views=50 does not fit"):
        policy.reset(np.array([0.0, 0.0, 0.3]))
    with pytest.raises(RuntimeError, match="reset"):
        FixedSpiralPolicy(25).command(None, START)


def test_no_exploration_descends_toward_the_best_grasp():
    policy = NoExplorationPolicy()
    grid = GridMap(GridSpec())
    policy.reset(START)
    np.testing.assert_array_equal(policy.command(grid, START), [0.0, 0.0, -1.0])  # no grasp yet
    _observe_grid_cell(grid, (0.0525, 0.0025), 0.9)
    v = policy.command(grid, np.array([0.0, 0.0, 0.4]))
    np.testing.assert_allclose(v[:2] / np.hypot(*v[:2]), [0.0525, 0.0025] / np.hypot(0.0525, 0.0025))
    assert np.hypot(*v[:2]) == pytest.approx(math.hypot(0.0525, 0.0025) / 0.1)
    above = policy.command(grid, np.array([0.0525, 0.0025, 0.3]))
    np.testing.assert_allclose(above, [0.0, 0.0, -1.0], atol=1e-12)
    far = policy.command(grid, np.array([-0.15, 0.0, 0.3]))  # capped: |v_z| >= 0.3
    assert far[2] == pytest.approx(-0.3) and far[0] > 0


def test_no_exploration_with_views_first_observes_only_at_the_start():
    policy = NoExplorationPolicy(views="first")
    policy.reset(START)
    assert policy.wants_observation(START) is True
    assert [policy.wants_observation(START - [0, 0, 0.01 * k]) for k in range(1, 5)] == [False] * 4
    assert policy.viewpoints == 1
    policy.reset(START)  # a new attempt observes again
    assert policy.wants_observation(START) is True
    everything = NoExplorationPolicy()
    everything.reset(START)
    assert all(everything.wants_observation(START) for _ in range(3)) and everything.viewpoints == 3
    with pytest.raises(ValueError, match=r"controller.views must be one of \['all', 'first'\], got 'last'"):
        NoExplorationPolicy(views="last")


def _observe_grid_cell(grid, xy, quality, times=50):
    pts = np.tile([[xy[0], xy[1], 0.02]], (times, 1))
    grid.add_observation(pts, np.full(times, quality), np.zeros(times), np.full(times, 0.03))


def test_single_view_observes_once_then_stops():
    policy = SingleViewPolicy()
    policy.reset(START)
    assert policy.wants_observation(START) is True
    assert policy.command(GridMap(GridSpec()), START) is None
    assert policy.wants_observation(START) is False
    assert policy.viewpoints == 1
