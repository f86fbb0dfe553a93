"""Statistics with the pile as the unit, on hand-made records."""

import math

import pytest

from mvp_tasks.experiment.statistics import (
    cleared_counts,
    clutter_slope,
    paired_difference,
    paired_ratio_difference,
    paired_slope,
    per_pile_rates,
    pile_counts,
    pile_picks_per_hour,
    pile_totals,
    success_rate,
)


def _records(per_pile: dict[int, tuple[int, int]], time=lambda objects: 3.0):
    """``per_pile``: pile -> (successes, failures); objects in the bin count down from 20."""
    records = []
    for pile, (k, f) in per_pile.items():
        outcomes = [True] * k + [False] * f
        for attempt, ok in enumerate(outcomes):
            objects = 20 - attempt
            records.append({"pile": pile, "attempt": attempt, "success": ok, "reason": "success" if ok else "missed",
                            "objects_in_bin": objects, "sim_time_s": time(objects), "viewpoints": 1})
        records.append({"pile": pile, "attempt": len(outcomes), "success": False, "reason": "no_grasp",
                        "objects_in_bin": 20 - len(outcomes), "sim_time_s": 99.0, "viewpoints": 1})
    return records


def test_pile_counts_leave_out_piles_that_ended_without_a_grasp():
    records = _records({0: (3, 1), 1: (1, 1)})
    assert pile_counts(records) == {0: (3, 4), 1: (1, 2)}
    assert per_pile_rates(records) == {0: 0.75, 1: 0.5}


def test_success_rate_pools_attempts_and_resamples_piles():
    records = _records({0: (9, 1), 1: (5, 5), 2: (2, 8), 3: (7, 3)})
    e = success_rate(records, samples=4000, seed=1)
    assert e.value == pytest.approx(23 / 40) and e.piles == 4
    assert e.low < e.value < e.high and e.low >= 0.2 and e.high <= 0.9
    assert success_rate(records, samples=4000, seed=1) == e      # seeded
    other = success_rate(records, samples=4000, seed=2)
    assert abs(other.low - e.low) <= 0.05 and abs(other.high - e.high) <= 0.05  # another stream, about the same
    same = success_rate(_records({0: (3, 1), 1: (3, 1), 2: (3, 1)}))
    assert (same.value, same.low, same.high) == (0.75, 0.75, 0.75)  # identical piles: no spread
    assert math.isnan(success_rate([]).value)


def test_paired_difference_uses_the_shared_piles_only():
    a = _records({0: (8, 2), 1: (6, 4), 2: (9, 1), 3: (5, 5)})
    b = _records({0: (6, 4), 1: (4, 6), 2: (7, 3), 5: (0, 10)})     # pile 5 has no twin
    d = paired_difference(a, b, samples=4000)
    assert d.piles == 3 and d.value == pytest.approx(23 / 30 - 17 / 30)
    assert d.low == pytest.approx(0.2) and d.high == pytest.approx(0.2)  # +2 of 10 on every pile
    zero = paired_difference(a, a)
    assert (zero.value, zero.low, zero.high) == (0.0, 0.0, 0.0)
    assert paired_difference(a, _records({9: (1, 1)})).piles == 0


def test_clutter_slope_recovers_a_line_in_any_field():
    records = _records({0: (6, 2), 1: (4, 4), 2: (7, 0)}, time=lambda n: 2.0 + 0.1 * n)
    slope, change = clutter_slope(records, samples=500)
    assert slope.value == pytest.approx(0.1) and slope.low == pytest.approx(0.1) and slope.high == pytest.approx(0.1)
    assert change.value == pytest.approx(19 * 0.1 / 2.1)
    assert slope.piles == 3
    for r in records:
        r["viewpoints"] = 30 + 2 * r["objects_in_bin"]
    _, views = clutter_slope(records, samples=500, field="viewpoints")
    assert views.value == pytest.approx(19 * 2 / 32)


def test_paired_interval_covers_a_known_difference_on_synthetic_piles():
    """Piles differ (each has its own difficulty), and on every pile row A succeeds 10 points more
    often than row B. Over 200 seeded experiments of 20 piles x 20 attempts the paired bootstrap's
    95 % interval holds the true +0.10 in most of them, and excludes 0 in most."""
    import numpy as np

    rng = np.random.default_rng(7)
    covered = excludes_zero = 0
    for _ in range(200):
        difficulty = rng.uniform(0.35, 0.75, size=20)
        a = {p: int(rng.binomial(20, d + 0.10)) for p, d in enumerate(difficulty)}
        b = {p: int(rng.binomial(20, d)) for p, d in enumerate(difficulty)}
        d = paired_difference(_records({p: (k, 20 - k) for p, k in a.items()}),
                              _records({p: (k, 20 - k) for p, k in b.items()}), samples=1000, seed=3)
        covered += d.low <= 0.10 <= d.high
        excludes_zero += d.low > 0.0
    # 178 of 200 (89 %): the percentile bootstrap over 20 piles covers a little less than 95 %
    assert 170 <= covered <= 200
    assert excludes_zero >= 150        # 172: 20 piles see a 10-point difference most of the time


def test_cleared_counts_are_deliveries_of_finished_piles_and_pair_like_rates():
    records = _records({0: (3, 1), 1: (1, 1), 2: (5, 0)})
    piles = [{"pile": 0, "objects": 20}, {"pile": 1, "objects": 10}]  # pile 2 did not finish
    assert cleared_counts(records, piles) == {0: (3, 20), 1: (1, 10)}
    other = cleared_counts(_records({0: (1, 0), 1: (0, 2)}), piles)
    d = paired_ratio_difference(cleared_counts(records, piles), other, samples=2000)
    assert d.piles == 2 and d.value == pytest.approx(4 / 30 - 1 / 30)
    assert d.low <= d.value <= d.high


def test_pile_totals_and_picks_per_hour_leave_out_reaches_that_executed_nothing():
    records = _records({0: (3, 1), 1: (1, 1)}, time=lambda objects: 2.0 * objects)  # the no_grasp takes 99 s
    assert pile_totals(records, "sim_time_s") == {0: (40 + 38 + 36 + 34, 4), 1: (40 + 38, 2)}
    assert pile_totals(records, "viewpoints") == {0: (4.0, 4), 1: (2.0, 2)}
    per_hour = pile_picks_per_hour(records)
    assert per_hour == {0: (3, 148 / 3600), 1: (1, 78 / 3600)}
    k, hours = (sum(v) for v in zip(*per_hour.values()))
    assert k / hours == pytest.approx(3600 / (226 / 6) * (4 / 6))  # the paper's MPPH of the pooled row
    d = paired_ratio_difference(pile_totals(records, "sim_time_s"), pile_totals(_records({0: (1, 0)}), "sim_time_s"))
    assert d.piles == 1 and d.value == pytest.approx(37.0 - 3.0)


def test_paired_slope_recovers_a_line_over_rows_on_the_same_piles():
    rows = {0.0: {0: (8, 10), 1: (6, 10), 2: (7, 10)}, 0.5: {0: (7, 10), 1: (5, 10), 2: (6, 10)},
            1.0: {0: (6, 10), 1: (4, 10), 2: (5, 10), 3: (0, 10)}}  # pile 3: one row only, left out
    e = paired_slope(rows, samples=2000)
    assert e.piles == 3 and e.value == pytest.approx(-0.2)
    assert e.low == pytest.approx(-0.2) and e.high == pytest.approx(-0.2)  # every pile falls alike
    noisy = {0.0: {0: (9, 10), 1: (5, 10)}, 1.0: {0: (6, 10), 1: (5, 10)}}
    e = paired_slope(noisy, samples=2000)
    assert e.value == pytest.approx(-0.15) and e.low == pytest.approx(-0.3) and e.high == pytest.approx(0.0)
    assert math.isnan(paired_slope({0.0: rows[0.0]}).value)


def test_paired_metric_names_what_it_can_pair():
    from mvp_tasks.experiment.statistics import paired_metric

    a, b = _records({0: (2, 0), 1: (1, 1)}), _records({0: (1, 1), 1: (1, 1)})
    assert paired_metric(a, b, "success").value == pytest.approx(0.25)
    assert paired_metric(a, b, "viewpoints").value == 0.0
    with pytest.raises(ValueError, match="metric='views'"):
        paired_metric(a, b, "views")
