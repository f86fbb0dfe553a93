"""Statistics with the pile as the unit: attempts on one pile are not independent.

Every figure here resamples whole piles (a seeded bootstrap): the success rate of a row, the
paired difference between two rows on the same piles (of success, time per pick, viewpoints or
MPPH), the slope of a rate against gamma over rows on the same piles, and the slope of time per
pick against the objects in the bin (the paper's Fig. 6). Records are attempt records as in
``results.jsonl``; ``NO_GRASP`` and ``PUSHED`` records are not attempts (``metrics.summarize``). numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mvp_tasks.experiment.records import is_grasp_attempt

#: Bootstrap resamples of the piles, and the stream they are drawn from.
BOOTSTRAP_SAMPLES = 10_000
BOOTSTRAP_SEED = 0


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its bootstrap interval (``level``, percentile method) over ``piles``."""

    value: float
    low: float
    high: float
    piles: int
    level: float = 0.95

    def as_pct(self) -> str:
        """e.g. "93.3 (86.0-97.1)"."""
        if self.value != self.value:
            return "-"
        return f"{100 * self.value:.1f} ({100 * self.low:.1f}-{100 * self.high:.1f})"


def pile_counts(records: list[dict]) -> dict[int, tuple[int, int]]:
    """Per pile: (successes, attempts), attempts being executed grasps."""
    counts: dict[int, list[int]] = {}
    for r in records:
        if not is_grasp_attempt(r):
            continue
        c = counts.setdefault(int(r["pile"]), [0, 0])
        c[0] += bool(r["success"])
        c[1] += 1
    return {pile: (k, n) for pile, (k, n) in counts.items()}


def _draws(n_piles: int, samples: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, n_piles, size=(samples, n_piles))


def _interval(values: np.ndarray, level: float) -> tuple[float, float]:
    tail = 100 * (1 - level) / 2
    lo, hi = np.nanpercentile(values, [tail, 100 - tail])
    return float(lo), float(hi)


def success_rate(records: list[dict], samples: int = BOOTSTRAP_SAMPLES, seed: int = BOOTSTRAP_SEED,
                 level: float = 0.95) -> Estimate:
    """The pooled success rate (successes / attempts) with a bootstrap interval over piles."""
    return pooled_ratio(pile_counts(records), samples, seed, level)


def pooled_ratio(counts: dict[int, tuple[int, int]], samples: int = BOOTSTRAP_SAMPLES, seed: int = BOOTSTRAP_SEED,
                 level: float = 0.95) -> Estimate:
    """sum k / sum n over piles ((k, n) per pile: successes and attempts, or objects delivered and
    objects) with a bootstrap interval over the piles."""
    if not counts:
        return Estimate(float("nan"), float("nan"), float("nan"), 0, level)
    k, n = np.array(list(counts.values()), dtype=float).T
    draws = _draws(len(k), samples, seed)
    with np.errstate(invalid="ignore"):
        rates = k[draws].sum(axis=1) / n[draws].sum(axis=1)
    return Estimate(float(k.sum() / n.sum()), *_interval(rates, level), len(k), level)


def per_pile_rates(records: list[dict]) -> dict[int, float]:
    """Per pile: its success rate."""
    return {pile: k / n for pile, (k, n) in sorted(pile_counts(records).items())}


def paired_difference(records_a: list[dict], records_b: list[dict], samples: int = BOOTSTRAP_SAMPLES,
                      seed: int = BOOTSTRAP_SEED, level: float = 0.95) -> Estimate:
    """Success rate of A minus that of B on the piles both ran, pooled per row, with a paired
    bootstrap interval: each resample draws the same piles for both rows."""
    return paired_ratio_difference(pile_counts(records_a), pile_counts(records_b), samples, seed, level)


def cleared_counts(records: list[dict], piles: list[dict]) -> dict[int, tuple[int, int]]:
    """Per finished pile (a ``piles.jsonl`` entry): (objects delivered, objects it started with).
    Delivered: in the drop bin at the pile's end (its ``fate_counts``); for piles recorded before
    fates were, the successful attempts."""
    started = {int(p["pile"]): int(p["objects"]) for p in piles}
    delivered = {int(p["pile"]): int(p["fate_counts"]["delivered"]) for p in piles if "fate_counts" in p}
    for pile in set(started) - set(delivered):
        delivered[pile] = sum(bool(r["success"]) for r in records if int(r["pile"]) == pile)
    return {pile: (delivered[pile], n) for pile, n in sorted(started.items()) if n > 0}


def paired_ratio_difference(a: dict[int, tuple[int, int]], b: dict[int, tuple[int, int]],
                            samples: int = BOOTSTRAP_SAMPLES, seed: int = BOOTSTRAP_SEED,
                            level: float = 0.95) -> Estimate:
    """sum k / sum n of A minus that of B over the piles both have ((k, n) per pile: successes and
    attempts, or objects delivered and objects), with a paired bootstrap interval over those piles."""
    common = sorted(set(a) & set(b))
    if not common:
        return Estimate(float("nan"), float("nan"), float("nan"), 0, level)
    ka, na = np.array([a[p] for p in common], dtype=float).T
    kb, nb = np.array([b[p] for p in common], dtype=float).T
    draws = _draws(len(common), samples, seed)
    with np.errstate(invalid="ignore"):
        diff = ka[draws].sum(1) / na[draws].sum(1) - kb[draws].sum(1) / nb[draws].sum(1)
    return Estimate(float(ka.sum() / na.sum() - kb.sum() / nb.sum()), *_interval(diff, level), len(common), level)


def pile_totals(records: list[dict], field: str) -> dict[int, tuple[float, int]]:
    """Per pile: (the sum of ``field`` over its attempts, its attempts); a row's mean of ``field``
    per attempt (time per pick, viewpoints) is the ratio of the sums over its piles."""
    totals: dict[int, list[float]] = {}
    for r in records:
        if is_grasp_attempt(r):
            t = totals.setdefault(int(r["pile"]), [0.0, 0])
            t[0] += float(r[field])
            t[1] += 1
    return {pile: (total, int(n)) for pile, (total, n) in totals.items()}


def pile_picks_per_hour(records: list[dict]) -> dict[int, tuple[int, float]]:
    """Per pile: (successes, the hours its attempts took); MPPH pooled over piles is the ratio of
    the sums, 3600 x successes / total time = 3600 / mean time per pick x success rate (Sec. VI)."""
    counts = pile_counts(records)
    return {pile: (counts[pile][0], total / 3600) for pile, (total, _) in pile_totals(records, "sim_time_s").items()}


#: The per-attempt field a paired metric totals per pile (success and MPPH have their own rules).
_TOTALLED = {"viewpoints": "viewpoints", "time": "sim_time_s"}


def paired_metric(records_a: list[dict], records_b: list[dict], metric: str) -> Estimate:
    """Row a minus row b on the piles both ran, with a paired pile-bootstrap interval: ``"success"``
    per attempt (a fraction), ``"mpph"`` (picks per hour of pick time), ``"viewpoints"`` (mean per
    attempt) or ``"time"`` (mean time per pick, s), each pooled over the shared piles."""
    if metric == "success":
        return paired_difference(records_a, records_b)
    if metric == "mpph":
        return paired_ratio_difference(pile_picks_per_hour(records_a), pile_picks_per_hour(records_b))
    if metric not in _TOTALLED:
        raise ValueError(f"metric={metric!r}: expected one of 'success', 'mpph', {', '.join(map(repr, _TOTALLED))}")
    field = _TOTALLED[metric]
    return paired_ratio_difference(pile_totals(records_a, field), pile_totals(records_b, field))


def paired_slope(rows: dict[float, dict[int, tuple[float, float]]], samples: int = BOOTSTRAP_SAMPLES,
                 seed: int = BOOTSTRAP_SEED, level: float = 0.95) -> Estimate:
    """Least-squares slope of a pooled ratio (sum k / sum n per row; (k, n) per pile) against the
    rows' x (gamma, say), over the piles every row ran, with a paired bootstrap: each resample
    draws the same piles for every row."""
    xs = sorted(rows)
    common = sorted(set.intersection(*(set(rows[x]) for x in xs))) if xs else []
    if len(xs) < 2 or not common:
        return Estimate(float("nan"), float("nan"), float("nan"), len(common), level)
    k = np.array([[rows[x][p][0] for p in common] for x in xs], dtype=float)  # (rows, piles)
    n = np.array([[rows[x][p][1] for p in common] for x in xs], dtype=float)
    x = np.array(xs, dtype=float)
    centred = (x - x.mean()) / ((x - x.mean()) ** 2).sum()

    def slope(chosen: np.ndarray) -> np.ndarray:  # chosen (samples, piles) -> (samples,)
        with np.errstate(invalid="ignore"):
            ratios = k[:, chosen].sum(axis=2) / n[:, chosen].sum(axis=2)  # (rows, samples)
        return centred @ ratios

    value = float(slope(np.arange(len(common))[None, :])[0])
    return Estimate(value, *_interval(slope(_draws(len(common), samples, seed)), level), len(common), level)


def clutter_slope(records: list[dict], samples: int = 2_000, seed: int = BOOTSTRAP_SEED,
                  level: float = 0.95, field: str = "sim_time_s") -> tuple[Estimate, Estimate]:
    """Fig. 6: least-squares slope of a per-attempt ``field`` against the objects in the bin, pooled
    over the row's grasp attempts, with a bootstrap interval over piles; and the relative change that
    slope makes from 1 object to 20, (f(20) - f(1)) / f(1). The default field is time per pick (s;
    the paper: +20 %); ``"viewpoints"`` measures the paper's reason for that rise, that MVP looks
    longer at a more cluttered bin (Sec. VI)."""
    by_pile: dict[int, list[tuple[float, float]]] = {}
    for r in records:
        if is_grasp_attempt(r):
            by_pile.setdefault(int(r["pile"]), []).append((float(r["objects_in_bin"]), float(r[field])))
    piles = [np.array(v) for _, v in sorted(by_pile.items())]
    nan = Estimate(float("nan"), float("nan"), float("nan"), len(piles), level)
    if not piles:
        return nan, nan

    def fit(chosen) -> tuple[float, float]:
        xy = np.concatenate(chosen)
        if len(xy) < 2 or np.ptp(xy[:, 0]) == 0:
            return float("nan"), float("nan")
        slope, intercept = np.polyfit(xy[:, 0], xy[:, 1], 1)
        t1 = slope + intercept
        return float(slope), float((19 * slope) / t1) if t1 > 0 else float("nan")

    slope, change = fit(piles)
    boot = np.array([fit([piles[i] for i in draw]) for draw in _draws(len(piles), samples, seed)])
    return (Estimate(slope, *_interval(boot[:, 0], level), len(piles), level),
            Estimate(change, *_interval(boot[:, 1], level), len(piles), level))
