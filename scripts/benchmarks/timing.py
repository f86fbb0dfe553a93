"""Timing helpers shared by the benchmark parts."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"


def median_s(fn: Callable[[], object], repeats: int, warmup: int = 1) -> float:
    """Median wall seconds of ``fn()`` over ``repeats`` runs, after ``warmup`` untimed runs."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def median_extra_s(base: Callable[[], object], more: Callable[[], object], repeats: int, warmup: int = 1) -> float:
    """Median wall seconds ``more()`` takes beyond ``base()``, the two timed alternately, so that a
    drift of the machine's speed moves both alike."""
    for _ in range(warmup):
        base()
        more()
    extra = []
    for _ in range(repeats):
        start = time.perf_counter()
        base()
        middle = time.perf_counter()
        more()
        extra.append((time.perf_counter() - middle) - (middle - start))
    return float(np.median(extra))
