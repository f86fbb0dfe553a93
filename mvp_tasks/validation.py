"""Checks of plugin parameters: each returns the value as its plain type or raises ValueError
naming the field, the value and what is allowed. numpy-free, simulator-free."""

from __future__ import annotations

import math
import numbers

__all__ = ["check_bool", "check_choice", "check_fraction", "check_in_range", "check_int", "check_nonnegative",
           "check_positive"]


def _is_real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def check_int(name: str, value, minimum: int | None = None) -> int:
    """``value`` as an int (>= ``minimum`` if given), else ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or (minimum is not None and value < minimum):
        allowed = "an integer" if minimum is None else f"an integer >= {minimum}"
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    return int(value)


def check_positive(name: str, value) -> float:
    """``value`` as a float if finite and > 0, else ValueError naming ``name``."""
    if not (_is_real(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def check_nonnegative(name: str, value) -> float:
    """``value`` as a float if finite and >= 0, else ValueError naming ``name``."""
    if not (_is_real(value) and value >= 0):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return float(value)


def check_fraction(name: str, value, low_open: bool = True) -> float:
    """``value`` as a float in (0, 1] (or [0, 1] with ``low_open=False``), else ValueError."""
    if not (_is_real(value) and (0.0 < value <= 1.0 if low_open else 0.0 <= value <= 1.0)):
        raise ValueError(f"{name} must be in {'(0, 1]' if low_open else '[0, 1]'}, got {value!r}")
    return float(value)


def check_in_range(name: str, value, low: float, high: float, unit: str = "") -> float:
    """``value`` as a float in [``low``, ``high``], else ValueError naming ``name``."""
    if not (_is_real(value) and low <= value <= high):
        raise ValueError(f"{name} must be a number in [{low:g}, {high:g}]{' ' + unit if unit else ''}, got {value!r}")
    return float(value)


def check_bool(name: str, value) -> bool:
    """``value`` if it is True or False, else ValueError naming ``name``."""
    if not isinstance(value, bool):
        raise ValueError(f"{name} must be true or false, got {value!r}")
    return value


def check_choice(name: str, value, choices) -> str:
    """``value`` if it is one of ``choices``, else ValueError naming ``name`` and the choices."""
    if value not in tuple(choices):
        raise ValueError(f"{name} must be one of {list(choices)}, got {value!r}")
    return value
