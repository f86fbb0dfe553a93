"""The paired comparisons of Table II's rows (Morrison et al. 2019, Sec. VI) and the paper's
findings beside ours: ``comparisons.md`` / ``.csv``, ``gamma.csv``, ``time_vs_objects.csv``,
``per_pile.csv`` and ``reproduces.md`` / ``.csv``."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from mvp_tasks.experiment.findings import finding_rows
from mvp_tasks.experiment.paper import PAPER_TABLE_II
from mvp_tasks.experiment.report import Run, write_csv
from mvp_tasks.experiment.rows import GRID_MAP, RowKey
from mvp_tasks.experiment.statistics import (
    cleared_counts,
    clutter_slope,
    paired_metric,
    paired_ratio_difference,
    paired_slope,
    per_pile_rates,
    pile_counts,
    pile_picks_per_hour,
)

#: The comparisons the paper makes (Morrison et al. 2019, Sec. VI): MVP against each baseline.
COMPARED = (RowKey.mvp(0.0), RowKey.mvp(0.2))
BASELINES = (RowKey.single_view(), RowKey.no_exploration(), RowKey.fixed(50))
#: The same comparison with ground-truth perception: MVP against a single view of the same grid map,
#: which tells the controller's share of a difference from the detector's.
ORACLE_PAIR = (RowKey.mvp(0.2, perception="oracle"), RowKey.single_view(perception="oracle", variant=GRID_MAP))
COMPARISON_COLUMNS = ("row", "against", "piles", "difference_pct", "ci95_low_pct", "ci95_high_pct",
                      "cleared_piles", "cleared_difference_pct", "cleared_ci95_low_pct", "cleared_ci95_high_pct",
                      "viewpoints_difference", "viewpoints_ci95_low", "viewpoints_ci95_high",
                      "time_difference_s", "time_ci95_low_s", "time_ci95_high_s",
                      "mpph_difference", "mpph_ci95_low", "mpph_ci95_high")
GAMMA_COLUMNS = ("gamma", "piles", "success_difference_pct", "success_ci95_low_pct", "success_ci95_high_pct",
                 "mpph_difference", "mpph_ci95_low", "mpph_ci95_high")
SLOPE_COLUMNS = ("configuration", "piles", "slope_s_per_object", "slope_ci95_low", "slope_ci95_high",
                 "change_1_to_20_pct", "change_ci95_low_pct", "change_ci95_high_pct",
                 "views_change_1_to_20_pct", "views_change_ci95_low_pct", "views_change_ci95_high_pct")


def comparison_rows(runs: list[Run]) -> list[dict]:
    """The paper's comparisons present among ``runs``, the oracle rows' pair (:data:`ORACLE_PAIR`),
    and each row beyond the paper against its row without the push: the paired differences on shared piles of the success rate (per attempt)
    and of the objects cleared (per object the finished piles started with)."""
    by_key = {run.key: run for run in runs}
    pairs = [(row, baseline) for row in COMPARED for baseline in BASELINES] + [ORACLE_PAIR]
    pairs += [(key, replace(key, recovery="none")) for key in by_key if key.recovery != "none"]
    rows = []
    for row, baseline in pairs:
        if row not in by_key or baseline not in by_key:
            continue
        a, b = by_key[row], by_key[baseline]
        d, v, t, m = (paired_metric(a.records, b.records, metric)
                      for metric in ("success", "viewpoints", "time", "mpph"))
        c = paired_ratio_difference(cleared_counts(a.records, a.piles), cleared_counts(b.records, b.piles))
        rows.append({"row": a.label, "against": b.label, "piles": d.piles, "difference_pct": 100 * d.value,
                     "ci95_low_pct": 100 * d.low, "ci95_high_pct": 100 * d.high, "cleared_piles": c.piles,
                     "cleared_difference_pct": 100 * c.value, "cleared_ci95_low_pct": 100 * c.low,
                     "cleared_ci95_high_pct": 100 * c.high,
                     "viewpoints_difference": v.value, "viewpoints_ci95_low": v.low, "viewpoints_ci95_high": v.high,
                     "time_difference_s": t.value, "time_ci95_low_s": t.low, "time_ci95_high_s": t.high,
                     "mpph_difference": m.value, "mpph_ci95_low": m.low, "mpph_ci95_high": m.high})
    return rows


def _gamma_runs(runs: list[Run]) -> dict[float, Run]:
    """The paper's MVP rows (the detector, no push) by gamma."""
    return {run.key.gamma: run for run in runs if run.key.is_paper_mvp}


def _paper_slope(field: str) -> float:
    """The least-squares slope of a column of the paper's MVP rows against gamma."""
    rows = sorted((key.gamma, getattr(row, field)) for key, row in PAPER_TABLE_II.items() if key.gamma is not None)
    return float(np.polyfit(*np.array(rows).T, 1)[0])


def gamma_rows(runs: list[Run]) -> tuple[list[dict], dict]:
    """Success and MPPH against gamma (the paper's Table II, MVP rows): each gamma's paired
    difference from gamma = 0 on the piles both ran; and the least-squares slopes of success and
    MPPH against gamma over the piles every MVP row ran (``statistics.paired_slope``: success as a
    fraction per unit gamma, MPPH per unit gamma)."""
    by_gamma = _gamma_runs(runs)
    if len(by_gamma) < 2 or 0.0 not in by_gamma:
        return [], {}
    base = by_gamma[0.0]
    rows = []
    for gamma, run in sorted(by_gamma.items()):
        d, m = (paired_metric(run.records, base.records, metric) for metric in ("success", "mpph"))
        rows.append({"gamma": gamma, "piles": d.piles, "success_difference_pct": 100 * d.value,
                     "success_ci95_low_pct": 100 * d.low, "success_ci95_high_pct": 100 * d.high,
                     "mpph_difference": m.value, "mpph_ci95_low": m.low, "mpph_ci95_high": m.high})
    success = paired_slope({g: pile_counts(r.records) for g, r in by_gamma.items()})
    picks = paired_slope({g: pile_picks_per_hour(r.records) for g, r in by_gamma.items()})
    return rows, {"success_per_gamma": success, "mpph_per_gamma": picks}


def slope_rows(runs: list[Run]) -> list[dict]:
    """Fig. 6 per row: time per pick against the objects in the bin, its slope and the 1 -> 20 change,
    and the 1 -> 20 change of the viewpoints per attempt."""
    rows = []
    for run in runs:
        slope, change = clutter_slope(run.records)
        _, views = clutter_slope(run.records, field="viewpoints")
        rows.append({"configuration": run.label, "piles": slope.piles, "slope_s_per_object": slope.value,
                     "slope_ci95_low": slope.low, "slope_ci95_high": slope.high,
                     "change_1_to_20_pct": 100 * change.value, "change_ci95_low_pct": 100 * change.low,
                     "change_ci95_high_pct": 100 * change.high, "views_change_1_to_20_pct": 100 * views.value,
                     "views_change_ci95_low_pct": 100 * views.low, "views_change_ci95_high_pct": 100 * views.high})
    return rows


def write_comparisons(runs: list[Run], out_dir: Path) -> Path:
    """``comparisons.md`` / ``.csv`` (MVP against the baselines, paired over piles), ``time_vs_objects.csv``
    (Fig. 6's slopes) and ``per_pile.csv`` (every row's success rate on every pile) in ``out_dir``."""
    out_dir = Path(out_dir)
    comparisons, slopes = comparison_rows(runs), slope_rows(runs)
    write_csv(out_dir / "comparisons.csv", COMPARISON_COLUMNS, comparisons)
    write_csv(out_dir / "time_vs_objects.csv", SLOPE_COLUMNS, slopes)
    write_csv(out_dir / "per_pile.csv", ("configuration", "pile", "success_rate_pct"),
               [{"configuration": run.label, "pile": pile, "success_rate_pct": 100 * rate}
                for run in runs for pile, rate in per_pile_rates(run.records).items()])
    lines = ["**MVP against the baselines** (the row minus the baseline, in points, on the piles both ran; "
             "95 % intervals of a paired bootstrap over those piles, 10,000 resamples, seeded. Success: per "
             "executed grasp. Cleared: objects delivered per object the finished piles started with, which "
             "does not reward a row for stopping early. The oracle rows: the same comparison with ground-truth "
             "perception, the controller's share of a difference without the detector's):", "",
             "| Row | Against | Piles | Success difference (points) | 95 % CI | Piles finished | "
             "Cleared difference (points) | 95 % CI |", "|---|---|---:|---:|---:|---:|---:|---:|"]
    lines += [f"| {c['row']} | {c['against']} | {c['piles']} | {c['difference_pct']:+.1f} | "
              f"{c['ci95_low_pct']:+.1f} to {c['ci95_high_pct']:+.1f} | {c['cleared_piles']} | "
              f"{c['cleared_difference_pct']:+.1f} | {c['cleared_ci95_low_pct']:+.1f} to "
              f"{c['cleared_ci95_high_pct']:+.1f} |" for c in comparisons]
    if not comparisons:
        lines.append("| (none of the paper's rows to compare are present) | | | | | | | |")
    else:
        lines += ["", "**Views, time and picks per hour** (the same pairs: the row minus the baseline in mean "
                  "viewpoints, mean time per pick (simulated s) and MPPH, each pooled over the shared piles, with "
                  "its paired-bootstrap 95 % interval):", "",
                  "| Row | Against | Piles | Viewpoints | 95 % CI | Time per pick (s) | 95 % CI | MPPH | 95 % CI |",
                  "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
        lines += [f"| {c['row']} | {c['against']} | {c['piles']} | {c['viewpoints_difference']:+.1f} | "
                  f"{c['viewpoints_ci95_low']:+.1f} to {c['viewpoints_ci95_high']:+.1f} | "
                  f"{c['time_difference_s']:+.2f} | {c['time_ci95_low_s']:+.2f} to {c['time_ci95_high_s']:+.2f} | "
                  f"{c['mpph_difference']:+.0f} | {c['mpph_ci95_low']:+.0f} to {c['mpph_ci95_high']:+.0f} |"
                  for c in comparisons]
    gammas, slopes_over_gamma = gamma_rows(runs)
    write_csv(out_dir / "gamma.csv", GAMMA_COLUMNS, gammas)
    if gammas:
        success, picks = slopes_over_gamma["success_per_gamma"], slopes_over_gamma["mpph_per_gamma"]
        lines += ["", "**Success and MPPH against gamma** (each MVP row minus gamma = 0 on the piles both ran, "
                  "paired-bootstrap 95 % intervals; the paper: success 80 % at gamma = 0 falling to 74 % at 0.7, "
                  "MPPH 273 rising to 308 at 0.2, then 292 at 0.7):", "",
                  "| Gamma | Piles | Success difference (points) | 95 % CI | MPPH difference | 95 % CI |",
                  "|---:|---:|---:|---:|---:|---:|"]
        lines += [f"| {g['gamma']:g} | {g['piles']} | {g['success_difference_pct']:+.1f} | "
                  f"{g['success_ci95_low_pct']:+.1f} to {g['success_ci95_high_pct']:+.1f} | "
                  f"{g['mpph_difference']:+.0f} | {g['mpph_ci95_low']:+.0f} to {g['mpph_ci95_high']:+.0f} |"
                  for g in gammas]
        lines += ["", f"Least-squares slopes against gamma over the {success.piles} piles every MVP row ran: "
                  f"success {100 * success.value:+.1f} points per unit gamma ({100 * success.low:+.1f} to "
                  f"{100 * success.high:+.1f}), MPPH {picks.value:+.0f} per unit gamma ({picks.low:+.0f} to "
                  f"{picks.high:+.0f}); the paper's nine MVP rows: {_paper_slope('success_pct'):+.1f} points "
                  f"and {_paper_slope('mpph'):+.0f}."]
    lines += ["", "**Time per pick against objects in the bin** (Fig. 6; least-squares over the row's attempts, "
              "95 % interval of a bootstrap over piles; the change is what the slope makes from 1 object to "
              "20, the paper: +20 %; viewpoints: the same fit of the viewpoints per attempt, the paper's "
              "reason for the rise, that MVP looks longer at a more cluttered bin):", "",
              "| Configuration | Piles | Slope (s per object) | 95 % CI | 1 -> 20 objects | 95 % CI | "
              "Viewpoints, 1 -> 20 objects | 95 % CI |",
              "|---|---:|---:|---:|---:|---:|---:|---:|"]
    lines += [f"| {r['configuration']} | {r['piles']} | {r['slope_s_per_object']:+.3f} | "
              f"{r['slope_ci95_low']:+.3f} to {r['slope_ci95_high']:+.3f} | {r['change_1_to_20_pct']:+.0f} % | "
              f"{r['change_ci95_low_pct']:+.0f} to {r['change_ci95_high_pct']:+.0f} % | "
              f"{r['views_change_1_to_20_pct']:+.0f} % | {r['views_change_ci95_low_pct']:+.0f} to "
              f"{r['views_change_ci95_high_pct']:+.0f} % |" for r in slopes]
    path = out_dir / "comparisons.md"
    path.write_text("\n".join(lines) + "\n")
    return path


FINDING_COLUMNS = ("claim", "unit", "paper", "ours", "ci95_low", "ci95_high", "piles", "verdict")


def write_findings(runs: list[Run], out_dir: Path) -> Path:
    """``reproduces.md`` / ``.csv`` in ``out_dir``: each of the paper's findings whose rows are
    present, the paper's figure beside ours and the verdict (``experiment.findings``)."""
    out_dir = Path(out_dir)
    rows = finding_rows({run.key: run.records for run in runs})
    write_csv(out_dir / "reproduces.csv", FINDING_COLUMNS, rows)
    lines = ["**What reproduces** (the paper's findings, Morrison et al. 2019, Sec. VI: each a paired difference "
             "between two rows on the piles both ran, or Fig. 6's rise of time per pick from 1 object to 20 over "
             "every MVP row; 95 % intervals of a paired bootstrap over piles. Held: our interval lies on the "
             "paper's side of zero; not held: on the other side, or it holds zero but not the paper's figure; "
             "unresolved: it holds both):", "",
             "| The paper's finding | Paper | Ours | 95 % CI | Piles | Verdict |", "|---|---:|---:|---:|---:|---|"]
    for r in rows:
        digits = 2 if r["unit"] == "s" else (0 if r["unit"] == "MPPH" else 1)
        fmt = f"{{:+.{digits}f}}"
        lines.append(f"| {r['claim']} | {fmt.format(r['paper'])} {r['unit']} | {fmt.format(r['ours'])} | "
                     f"{fmt.format(r['ci95_low'])} to {fmt.format(r['ci95_high'])} | {r['piles']} | {r['verdict']} |")
    if not rows:
        lines.append("| (none of the rows the findings compare are present) | | | | | |")
    path = out_dir / "reproduces.md"
    path.write_text("\n".join(lines) + "\n")
    return path
