"""The parameter checks of mvp_tasks.validation: what each accepts and how it names a bad value."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mvp_tasks.validation import (
    check_below,
    check_in_range,
    check_int,
    check_nonnegative,
    check_number,
    check_optional_choice,
    check_optional_int,
)


def test_int_checks_name_the_key_the_value_and_the_bounds():
    assert check_int("g.n", np.int64(3), 1, 5) == 3 and type(check_int("g.n", np.int64(3))) is int
    with pytest.raises(ValueError, match=r"g.n must be an integer in \[16, 4096\], got 8"):
        check_int("g.n", 8, 16, 4096)
    with pytest.raises(ValueError, match="g.n must be an integer <= 60, got 61"):
        check_int("g.n", 61, maximum=60)
    for bad in (True, 2.0, "3"):
        with pytest.raises(ValueError, match="g.n must be an integer"):
            check_int("g.n", bad)
    assert check_optional_int("g.t", None, 1) is None and check_optional_int("g.t", 2, 1) == 2
    with pytest.raises(ValueError, match="g.t must be an integer >= 1 or null, got 0"):
        check_optional_int("g.t", 0, 1)


def test_number_checks_keep_their_intervals():
    assert check_number("g.x", -1) == -1.0
    with pytest.raises(ValueError, match="g.x must be a finite number, got nan"):
        check_number("g.x", math.nan)
    assert check_nonnegative("g.x", math.inf, finite=False) == math.inf
    with pytest.raises(ValueError, match="g.x must be a number >= 0, got nan"):
        check_nonnegative("g.x", math.nan, finite=False)
    with pytest.raises(ValueError, match="g.x must be a finite number >= 0, got inf"):
        check_nonnegative("g.x", math.inf)
    assert check_in_range("g.x", 0.08, 0.0, 0.08, "m", low_open=True) == 0.08
    with pytest.raises(ValueError, match=r"g.x must be a number in \(0, 0.08\] m, got 0"):
        check_in_range("g.x", 0, 0.0, 0.08, "m", low_open=True)
    with pytest.raises(ValueError, match=r"g.x must be a number in \[0, 1\), got 1"):
        check_in_range("g.x", 1, 0.0, 1.0, high_open=True)


def test_below_names_both_fields():
    assert check_below("g.lo", 1, "g.hi", math.inf) == 1 and check_below("g.lo", 2, "g.hi", 2, inclusive=True) == 2
    with pytest.raises(ValueError, match="g.lo must be below g.hi=2, got 2"):
        check_below("g.lo", 2, "g.hi", 2)
    with pytest.raises(ValueError, match="g.lo must be at most g.hi=2, got 3"):
        check_below("g.lo", 3, "g.hi", 2, inclusive=True)


def test_optional_choice_takes_null():
    assert check_optional_choice("g.c", None, ["a"]) is None and check_optional_choice("g.c", "a", ["a"]) == "a"
    with pytest.raises(ValueError, match=r"g.c must be null or one of \['a', 'b'\], got 'x'"):
        check_optional_choice("g.c", "x", ["a", "b"])


@pytest.mark.parametrize(("make", "message"), [
    (lambda: _sensor(width=300.5), r"sensor.width must be an integer in \[16, 4096\], got 300.5"),
    (lambda: _sensor(fov_y_deg=200.0), r"sensor.fov_y_deg must be a number in \[1, 150\] deg, got 200.0"),
    (lambda: _sensor(min_range_m=2.0, max_range_m=1.0), "sensor.min_range_m must be below sensor.max_range_m=1.0, "
                                                         "got 2.0"),
    (lambda: _d435(baseline_m=-1.0), "sensor.baseline_m must be a number >= 0, got -1.0"),
    (lambda: _d435(random_dropout=2.0), r"sensor.random_dropout must be in \[0, 1\], got 2.0"),
    (lambda: _oracle(crop_size=0), "perception.crop_size must be an integer >= 1, got 0"),
    (lambda: _oracle(occlusion_tolerance_m=0.0), "perception.occlusion_tolerance_m must be a finite number > 0, "
                                                 "got 0.0"),
    (lambda: _ggcnn(num_threads=0), "perception.num_threads must be an integer >= 1 or null, got 0"),
    (lambda: _ggcnn(sigmas=(2.0, -1.0, 1.0)), "perception.sigma_angle must be a finite number >= 0, got -1.0"),
    (lambda: _ggcnn(retain_heap="yes"), "perception.retain_heap must be true or false, got 'yes'"),
    (lambda: _decomposition(threshold=5.0), r"objects.decomposition.threshold must be a number in \[0.01, 1\], "
                                            "got 5.0"),
    (lambda: _decomposition(max_convex_hull=0), r"objects.decomposition.max_convex_hull must be >= 1 or -1 "
                                                r"\(no limit\), got 0"),
])
def test_plugins_name_their_config_keys(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_ggcnn_names_the_network_key():
    from mvp_tasks.perception.ggcnn import GGCNNPredictor

    with pytest.raises(ValueError, match=r"perception.network must be null or one of \['ggcnn', 'ggcnn2', "
                                         r"'resunet'\], got 'unet'"):
        GGCNNPredictor(network="unet")


def _sensor(**kwargs):
    from mvp_tasks.sensors.depth import IdealDepth

    return IdealDepth(**kwargs)


def _d435(**kwargs):
    from mvp_tasks.sensors.depth import D435Depth

    return D435Depth(**kwargs)


def _oracle(**kwargs):
    from mvp_tasks.perception.oracle import OracleGraspPredictor

    return OracleGraspPredictor(**kwargs)


def _ggcnn(**kwargs):
    from mvp_tasks.perception.ggcnn import GGCNNPredictor
    from mvp_tasks.perception.networks import build_network

    return GGCNNPredictor.from_network(build_network("ggcnn2"), **kwargs)


def _decomposition(**kwargs):
    from mvp_tasks.objects.decomposition import DecompositionParams

    return DecompositionParams(**kwargs)
