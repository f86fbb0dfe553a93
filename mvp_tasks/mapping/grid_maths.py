"""The grid map's per-cell statistics (Morrison et al. 2019, Sec. IV-A, Eq. 2): the quality
entropy and the axial mean of grasp angles; its geometry, ``GridSpec``, is shared data
(``mvp_tasks.datatypes``). numpy only.
"""

from __future__ import annotations

import math

import numpy as np

from mvp_tasks.datatypes import GridSpec

__all__ = ["GridSpec", "axial_mean_rad", "halve_direction", "quality_entropy"]


def quality_entropy(counts: np.ndarray) -> np.ndarray:
    """Shannon entropy in nats over the last axis of a histogram (Morrison et al. 2019, Eq. 2).

    H(q) = -sum_i p_i log p_i with p = counts / S, S = sum(counts), and 0 log 0 = 0, computed as
    log S - sum_i c_i log c_i / S. An empty histogram (all counts 0, only possible with
    ``prior_count=0``) knows nothing: it gets log(N_q), the maximum.
    """
    c = np.asarray(counts, dtype=np.float64)
    ones = np.ones(c.shape[-1])
    total = c @ ones
    if np.all(c > 0):
        clogc = (c * np.log(c)) @ ones
    else:
        logc = np.zeros_like(c)
        np.log(c, out=logc, where=c > 0)
        clogc = (c * logc) @ ones
    with np.errstate(invalid="ignore", divide="ignore"):
        h = np.log(total) - clogc / total
    return np.where(total > 0, np.maximum(h, 0.0), math.log(c.shape[-1]))


def axial_mean_rad(angle_rad: np.ndarray, weights: np.ndarray, axis: int = -1) -> np.ndarray:
    """Weighted mean of axial angles (defined mod pi), in [0, pi).

    Doubles the angles, averages the unit vectors (cos 2phi, sin 2phi) with the weights and
    halves the result's direction, as the authors' code does (the paper's printed formula
    averages phi itself, which would put 5 deg and 175 deg at 90 deg). Where the weighted vector
    is zero the result is 0.
    """
    angle_rad = np.asarray(angle_rad, dtype=np.float64)
    weights = np.asarray(weights, dtype=np.float64)
    s = (weights * np.sin(2.0 * angle_rad)).sum(axis=axis)
    c = (weights * np.cos(2.0 * angle_rad)).sum(axis=axis)
    return halve_direction(s, c)


def halve_direction(s: np.ndarray, c: np.ndarray) -> np.ndarray:
    s = np.asarray(s, dtype=np.float64)
    c = np.asarray(c, dtype=np.float64)
    scale = np.maximum(np.abs(s), np.abs(c))
    zero = scale <= 1e-12 * np.maximum(1.0, scale.max(initial=0.0))
    a = np.mod(0.5 * np.arctan2(s, c), np.pi)
    a = np.where(zero | (a >= np.pi), 0.0, a)
    return a
