"""Shared pieces of the viewpoint policies: parameter checks and the constant-speed velocity rule.

Every policy commands a unit velocity in the world frame (z up) that the arm scales by the
reaching speed (0.1 m/s, Morrison et al. 2019, Table I). The horizontal part points at the
policy's target; the vertical part is negative and fills |v| = 1 (Sec. IV-C). numpy only.
"""

from __future__ import annotations

import math

import numpy as np

from mvp_tasks.validation import check_below, check_fraction, check_number, check_positive

__all__ = [
    "ObservesEveryStep",
    "as_xyz",
    "check_fraction",
    "check_heights",
    "check_positive",
    "descending_velocity",
]


def check_heights(group: str, z_max_m, z_min_m) -> tuple[float, float]:
    """(z_max_m, z_min_m) as floats, finite with z_min_m < z_max_m, else ValueError naming the
    config keys ``group.z_max_m`` / ``group.z_min_m``."""
    check_number(f"{group}.z_max_m", z_max_m)
    check_number(f"{group}.z_min_m", z_min_m)
    check_below(f"{group}.z_min_m", z_min_m, f"{group}.z_max_m", z_max_m)
    return float(z_max_m), float(z_min_m)


def as_xyz(name: str, value) -> np.ndarray:
    """``value`` as a (3,) float64 array of finite numbers, else ValueError naming ``name``."""
    p = np.asarray(value, dtype=np.float64).reshape(-1)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be 3 finite numbers (x, y, z metres), got {value!r}")
    return p


def descending_velocity(horizontal_xy: np.ndarray, max_horizontal: float) -> np.ndarray:
    """Unit velocity (3,) whose horizontal part is ``horizontal_xy`` with its norm capped at
    ``max_horizontal`` (< 1) and whose vertical part is negative and fills |v| = 1 exactly."""
    h = np.asarray(horizontal_xy, dtype=np.float64).reshape(2)
    norm = float(np.hypot(h[0], h[1]))
    if norm > max_horizontal:
        h = h * (max_horizontal / norm)
        norm = max_horizontal
    v = np.array([h[0], h[1], -math.sqrt(max(0.0, 1.0 - norm * norm))])
    return v / np.linalg.norm(v)


class ObservesEveryStep:
    """Viewpoint bookkeeping of the policies that observe at every 10 Hz control step
    (MVP and no exploration); the class name prefixes their error messages."""

    _viewpoints = 0

    @property
    def viewpoints(self) -> int:
        """How many times ``wants_observation`` returned True since ``reset``."""
        return self._viewpoints

    def reset(self, start_xyz: np.ndarray) -> None:
        """Start an attempt from ``start_xyz``."""
        as_xyz(f"{type(self).__name__}.reset: start_xyz", start_xyz)
        self._viewpoints = 0

    def wants_observation(self, camera_xyz: np.ndarray) -> bool:
        """Observes at every control step."""
        as_xyz(f"{type(self).__name__}.wants_observation: camera_xyz", camera_xyz)
        self._viewpoints += 1
        return True
