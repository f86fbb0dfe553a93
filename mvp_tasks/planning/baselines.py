"""The baselines of Morrison, Corke, Leitner (ICRA 2019, Sec. V-B), as viewpoint policies.

- ``SingleViewPolicy``: one observation from the start (z_max above the bin centre), then grasp.
- ``NoExplorationPolicy``: descend while moving toward the current best grasp, the "align with
  the best grasp" heuristic of Gualtieri et al.
- ``FixedSpiralPolicy``: the authors' fixed data-collection trajectory: one turn of a spiral
  over the descent with a constant vertical share, ``n_views`` evenly spaced observations.

All command unit velocities in the world frame (z up) and end at ``z_min_m``. numpy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mvp_tasks.planning.base import (
    ObservesEveryStep,
    as_xyz,
    check_fraction,
    check_heights,
    check_positive,
    descending_velocity,
)
from mvp_tasks.validation import check_choice, check_int

__all__ = [
    "FixedSpiralPolicy",
    "NoExplorationPolicy",
    "SingleViewPolicy",
    "SpiralLayout",
    "layout_spiral",
]


class SingleViewPolicy:
    """One observation at the start of the reach, then the reach is over (Sec. V-B).

    ``z_max_m`` / ``z_min_m`` are the heights the loop starts the camera at and that the other
    policies end at; this policy only reports them.
    """

    def __init__(self, z_max_m: float = 0.5, z_min_m: float = 0.2) -> None:
        self.z_max_m, self.z_min_m = check_heights("controller", z_max_m, z_min_m)
        self._viewpoints = 0

    @property
    def viewpoints(self) -> int:
        """How many times ``wants_observation`` returned True since ``reset`` (0 or 1)."""
        return self._viewpoints

    def reset(self, start_xyz: np.ndarray) -> None:
        """Start an attempt from ``start_xyz``."""
        as_xyz("SingleViewPolicy.reset: start_xyz", start_xyz)
        self._viewpoints = 0

    def wants_observation(self, camera_xyz: np.ndarray) -> bool:
        """True on the first call after ``reset`` only."""
        as_xyz("SingleViewPolicy.wants_observation: camera_xyz", camera_xyz)
        if self._viewpoints:
            return False
        self._viewpoints = 1
        return True

    def command(self, grid, camera_xyz: np.ndarray) -> np.ndarray | None:
        """Always None: the grasp is executed from the single view."""
        as_xyz("SingleViewPolicy.command: camera_xyz", camera_xyz)
        return None


class NoExplorationPolicy(ObservesEveryStep):
    """Reach down while moving horizontally toward the current best grasp (Sec. V-B).

    The horizontal part is (best grasp xy - camera xy) / ``window_m``, its norm capped at
    sqrt(1 - min_descent_share^2); the vertical part descends and fills |v| = 1. With no grasp
    yet, or right above it, straight down. Stops within half a step
    (``speed_mps * control_period_s / 2``) above ``z_min_m``.

    ``views``: ``"all"`` observes at every step (the baseline); ``"first"`` only at the start,
    an ablation that reaches like the baseline but grasps from the single view's map, which
    separates what fusing views does from what ending the reach low does.
    """

    VIEWS = ("all", "first")

    def __init__(
        self,
        z_max_m: float = 0.5,
        z_min_m: float = 0.2,
        window_m: float = 0.1,
        min_descent_share: float = 0.3,
        control_period_s: float = 0.1,
        speed_mps: float = 0.1,
        views: str = "all",
    ) -> None:
        self.z_max_m, self.z_min_m = check_heights("controller", z_max_m, z_min_m)
        self.views = check_choice("controller.views", views, self.VIEWS)
        self.window_m = check_positive("controller.window_m", window_m)
        self.min_descent_share = check_fraction("controller.min_descent_share", min_descent_share, low_open=False)
        self.control_period_s = check_positive("controller.control_period_s", control_period_s)
        self.speed_mps = check_positive("controller.speed_mps", speed_mps)
        self._max_horizontal = math.sqrt(1.0 - self.min_descent_share**2)
        self._stop_tolerance_m = 0.5 * self.speed_mps * self.control_period_s
        self._viewpoints = 0

    def wants_observation(self, camera_xyz: np.ndarray) -> bool:
        """At every step, or (``views="first"``) at the first one only."""
        if self.views == "first" and self._viewpoints:
            as_xyz("NoExplorationPolicy.wants_observation: camera_xyz", camera_xyz)
            return False
        return super().wants_observation(camera_xyz)

    def command(self, grid, camera_xyz: np.ndarray) -> np.ndarray | None:
        """Unit velocity (3,) toward the best grasp, descending; None at ``z_min_m``."""
        p = as_xyz("NoExplorationPolicy.command: camera_xyz", camera_xyz)
        if p[2] <= self.z_min_m + self._stop_tolerance_m:
            return None
        best = grid.best_grasp()
        horizontal = np.zeros(2) if best is None else (best.center_xyz[:2] - p[:2]) / self.window_m
        return descending_velocity(horizontal, self._max_horizontal)


@dataclass(frozen=True)
class SpiralLayout:
    """A spiral reach laid out for a fixed control rate (see ``layout_spiral``).

    ``waypoints_xy`` (N + 1, 2): the horizontal position after each of the N steps (row 0 the
    start); ``step_dz_m``: the drop per step; ``step_dxy_m``: the horizontal advance per step;
    ``start_z_m``; ``view_steps``: the sorted steps (0 ... N) at which a view is taken.
    """

    waypoints_xy: np.ndarray
    step_dz_m: float
    step_dxy_m: float
    start_z_m: float
    view_steps: np.ndarray

    @property
    def steps(self) -> int:
        """N, the number of control steps of the reach."""
        return self.waypoints_xy.shape[0] - 1


def layout_spiral(
    start_xyz: np.ndarray,
    z_min_m: float,
    radius_m: float,
    turns: float,
    step_m: float,
    n_views: int,
) -> SpiralLayout:
    """Lay out the fixed spiral from ``start_xyz`` down to ``z_min_m`` (Sec. V-B).

    The horizontal path is an Archimedean spiral about the start's xy, rho = R theta / theta_end,
    ``turns`` turns, going out to about ``radius_m``. The descent is linear in path length (a
    constant vertical share), and the path is split into N whole control steps of ``step_m``
    (speed x period): N = ceil(length / step_m), each dropping (z_start - z_min) / N, and the
    spiral is scaled by the few per cent that makes its length N * horizontal step. The views
    are the steps round(linspace(0, N, n_views)); ValueError if N + 1 < n_views.
    """
    start = as_xyz("layout_spiral: start_xyz", start_xyz)
    drop = start[2] - z_min_m
    if not drop > 0:
        raise ValueError(
            f"layout_spiral: the start must be above z_min_m={z_min_m!r}, got start z={start[2]!r}"
        )
    samples = max(64, math.ceil(4096 * turns))
    theta = np.linspace(0.0, 2.0 * math.pi * turns, samples + 1)
    rho = radius_m * theta / theta[-1]
    dense = np.stack([rho * np.cos(theta), rho * np.sin(theta)], axis=1)
    seg = np.hypot(*np.diff(dense, axis=0).T)
    length_xy = float(seg.sum())
    steps = max(1, math.ceil(math.hypot(length_xy, drop) / step_m - 1e-9))
    dz = drop / steps
    dxy = math.sqrt(max(0.0, step_m * step_m - dz * dz))
    scale = steps * dxy / length_xy
    arc = np.concatenate([[0.0], np.cumsum(seg)]) * scale
    targets = np.minimum(np.arange(steps + 1) * dxy, arc[-1])
    waypoints = np.stack(
        [np.interp(targets, arc, dense[:, 0] * scale), np.interp(targets, arc, dense[:, 1] * scale)],
        axis=1,
    ) + start[:2]
    if steps + 1 < n_views:
        raise ValueError(
            f"controller.n_views={n_views} does not fit: the spiral from z={start[2]:.3g} m "
            f"to z_min_m={z_min_m:.3g} m with radius_m={radius_m:.3g} and turns={turns:.3g} takes "
            f"{steps} steps of {step_m:.3g} m, so at most {steps + 1} views; lower n_views or "
            f"lengthen the path (radius_m, turns)"
        )
    view_steps = np.round(np.linspace(0.0, steps, n_views)).astype(np.int64)
    return SpiralLayout(waypoints, dz, dxy, float(start[2]), view_steps)


class FixedSpiralPolicy:
    """The authors' fixed spiral data collection with ``n_views`` views (Sec. V-B).

    ``reset(start_xyz)`` lays out one turn (``turns``) of an Archimedean spiral of about
    ``radius_m`` about the start's xy, descending to ``z_min_m`` with a constant vertical share
    at ``speed_mps`` for whole ``control_period_s`` steps (see ``layout_spiral``); ``n_views``
    observations are spread evenly over the steps. The step is read off the camera's height,
    so a repeated call at the same position neither observes twice nor skips ahead. Each command
    steers the horizontal part toward the next waypoint from where the camera is.
    """

    def __init__(
        self,
        n_views: int,
        z_max_m: float = 0.5,
        z_min_m: float = 0.2,
        radius_m: float = 0.12,
        turns: float = 1.0,
        control_period_s: float = 0.1,
        speed_mps: float = 0.1,
    ) -> None:
        self.n_views = check_int("controller.n_views", n_views, 1)
        self.z_max_m, self.z_min_m = check_heights("controller", z_max_m, z_min_m)
        self.radius_m = check_positive("controller.radius_m", radius_m)
        self.turns = check_positive("controller.turns", turns)
        self.control_period_s = check_positive("controller.control_period_s", control_period_s)
        self.speed_mps = check_positive("controller.speed_mps", speed_mps)
        self.layout: SpiralLayout | None = None
        self._views: frozenset[int] = frozenset()
        self._observed: set[int] = set()
        # Fail at construction, not mid-experiment, if n_views cannot fit from z_max_m.
        layout_spiral(
            np.array([0.0, 0.0, self.z_max_m]), self.z_min_m, self.radius_m, self.turns,
            self.speed_mps * self.control_period_s, self.n_views,
        )

    @property
    def viewpoints(self) -> int:
        """How many times ``wants_observation`` returned True since ``reset``."""
        return len(self._observed)

    def reset(self, start_xyz: np.ndarray) -> None:
        """Lay the spiral out from ``start_xyz`` (ValueError if n_views does not fit)."""
        start = as_xyz("FixedSpiralPolicy.reset: start_xyz", start_xyz)
        self.layout = layout_spiral(
            start, self.z_min_m, self.radius_m, self.turns,
            self.speed_mps * self.control_period_s, self.n_views,
        )
        self._views = frozenset(int(k) for k in self.layout.view_steps)
        self._observed = set()

    def _step_of(self, name: str, camera_xyz: np.ndarray) -> tuple[SpiralLayout, np.ndarray, int]:
        if self.layout is None:
            raise RuntimeError(f"FixedSpiralPolicy.{name}: call reset(start_xyz) first")
        p = as_xyz(f"FixedSpiralPolicy.{name}: camera_xyz", camera_xyz)
        lay = self.layout
        k = round((lay.start_z_m - p[2]) / lay.step_dz_m)
        return lay, p, min(max(k, 0), lay.steps)

    def wants_observation(self, camera_xyz: np.ndarray) -> bool:
        """True at the view steps, once each."""
        _, _, k = self._step_of("wants_observation", camera_xyz)
        if k in self._views and k not in self._observed:
            self._observed.add(k)
            return True
        return False

    def command(self, grid, camera_xyz: np.ndarray) -> np.ndarray | None:
        """Unit velocity (3,) along the spiral; None once the last step is reached."""
        lay, p, k = self._step_of("command", camera_xyz)
        if k >= lay.steps:
            return None
        offset = lay.waypoints_xy[k + 1] - p[:2]
        norm = float(np.hypot(offset[0], offset[1]))
        if norm < 1e-12:
            offset = lay.waypoints_xy[k + 1] - lay.waypoints_xy[k]
            norm = float(np.hypot(offset[0], offset[1]))
        step_m = self.speed_mps * self.control_period_s
        v = np.array([*(offset * (lay.step_dxy_m / norm)), -lay.step_dz_m]) / step_m
        return v / np.linalg.norm(v)
