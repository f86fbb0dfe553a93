"""Checks of plugin parameters: each returns the value as its plain type or raises ValueError
naming the field, the value and what is allowed. numpy-free, simulator-free.

``name`` is the parameter's config key as a user writes it on the command line, the Hydra group
and the field (``controller.gamma``, ``arm.speed_mps``), so that a message says what to change.
"""

from __future__ import annotations

import math
import numbers

__all__ = ["check_below", "check_bool", "check_choice", "check_fraction", "check_in_range", "check_int",
           "check_nonnegative", "check_number", "check_optional_choice", "check_optional_int", "check_positive"]


def _is_real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def _int_allowed(minimum: int | None, maximum: int | None) -> str:
    if minimum is not None and maximum is not None:
        return f"an integer in [{minimum}, {maximum}]"
    if minimum is not None:
        return f"an integer >= {minimum}"
    return "an integer" if maximum is None else f"an integer <= {maximum}"


def _is_int(value, minimum: int | None, maximum: int | None) -> bool:
    return (not isinstance(value, bool) and isinstance(value, numbers.Integral)
            and (minimum is None or value >= minimum) and (maximum is None or value <= maximum))


def check_int(name: str, value, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` as an int (in [``minimum``, ``maximum``], either bound optional), else ValueError naming ``name``."""
    if not _is_int(value, minimum, maximum):
        raise ValueError(f"{name} must be {_int_allowed(minimum, maximum)}, got {value!r}")
    return int(value)


def check_optional_int(name: str, value, minimum: int | None = None) -> int | None:
    """None (a config's null), or ``value`` as an int (>= ``minimum`` if given), else ValueError naming ``name``."""
    if value is None:
        return None
    if not _is_int(value, minimum, None):
        raise ValueError(f"{name} must be {_int_allowed(minimum, None)} or null, got {value!r}")
    return int(value)


def check_number(name: str, value) -> float:
    """``value`` as a float if it is a finite number, else ValueError naming ``name``."""
    if not _is_real(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return float(value)


def check_positive(name: str, value) -> float:
    """``value`` as a float if finite and > 0, else ValueError naming ``name``."""
    if not (_is_real(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def check_nonnegative(name: str, value, finite: bool = True) -> float:
    """``value`` as a float if >= 0 and finite (``finite=False``: +inf allowed too), else ValueError naming
    ``name``."""
    real = _is_real(value) if finite else (
        isinstance(value, numbers.Real) and not isinstance(value, bool) and not math.isnan(value))
    if not (real and value >= 0):
        raise ValueError(f"{name} must be a {'finite ' if finite else ''}number >= 0, got {value!r}")
    return float(value)


def check_fraction(name: str, value, low_open: bool = True) -> float:
    """``value`` as a float in (0, 1] (or [0, 1] with ``low_open=False``), else ValueError."""
    if not (_is_real(value) and (0.0 < value <= 1.0 if low_open else 0.0 <= value <= 1.0)):
        raise ValueError(f"{name} must be in {'(0, 1]' if low_open else '[0, 1]'}, got {value!r}")
    return float(value)


def check_in_range(name: str, value, low: float, high: float, unit: str = "", low_open: bool = False,
                   high_open: bool = False) -> float:
    """``value`` as a float in [``low``, ``high``] (an end left out with ``low_open`` / ``high_open``), else
    ValueError naming ``name``."""
    above = _is_real(value) and (low < value if low_open else low <= value)
    if not (above and (value < high if high_open else value <= high)):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise ValueError(f"{name} must be a number in {interval}{' ' + unit if unit else ''}, got {value!r}")
    return float(value)


def check_below(name: str, value, bound_name: str, bound, inclusive: bool = False):
    """``value`` (unchanged) if it is a finite number below ``bound``, the value of the field ``bound_name``
    (at most ``bound`` with ``inclusive``), else ValueError naming both fields."""
    if not (_is_real(value) and (value <= bound if inclusive else value < bound)):
        raise ValueError(f"{name} must be {'at most' if inclusive else 'below'} {bound_name}={bound!r}, "
                         f"got {value!r}")
    return value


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


def check_optional_choice(name: str, value, choices) -> str | None:
    """None (a config's null), or ``value`` if it is one of ``choices``, else ValueError naming ``name``."""
    if value is not None and value not in tuple(choices):
        raise ValueError(f"{name} must be null or one of {list(choices)}, got {value!r}")
    return value
