"""The paper's findings (Morrison et al. 2019, Sec. VI) set against ours: each claim, the paper's
figure, our figure with its pile-bootstrap interval, and whether it holds.

A finding is a paired difference between two rows on the piles both ran (success in points,
MPPH, viewpoints or time per pick), or the rise of time per pick from 1 object to 20, pooled
over the MVP rows (Fig. 6). Every claim of the paper here is a direction, so the verdict is:
``held`` when our interval lies wholly on the paper's side of zero; ``not held`` when it lies
wholly on the other side, or when it holds zero but not the paper's figure (the paper's effect is
outside what we measured); ``unresolved`` when it holds both zero and the paper's figure.
"""

from __future__ import annotations

from dataclasses import dataclass

from mvp_tasks.experiment.paper import PAPER_TABLE_II
from mvp_tasks.experiment.rows import RowKey
from mvp_tasks.experiment.statistics import Estimate, clutter_slope, paired_metric

#: What a finding compares: the paper's Table II column and how our records give it.
METRICS = {"success": ("success_pct", "points"), "mpph": ("mpph", "MPPH"), "viewpoints": ("viewpoints", "viewpoints"),
           "time": ("time_s", "s")}
HELD, NOT_HELD, UNRESOLVED = "held", "not held", "unresolved"


@dataclass(frozen=True)
class Finding:
    """One claim: ``row`` minus ``against`` in ``metric`` (:data:`METRICS`); ``against`` None:
    the rise of time per pick from 1 object to 20 over the MVP rows (``metric`` "time_rise", %)."""

    claim: str
    row: RowKey | None
    against: RowKey | None
    metric: str

    def paper(self) -> float:
        """The paper's figure for the claim, from its Table II (Fig. 6's +20 % for the time rise)."""
        if self.metric == "time_rise":
            return 20.0
        column = METRICS[self.metric][0]
        return getattr(PAPER_TABLE_II[self.row], column) - getattr(PAPER_TABLE_II[self.against], column)


#: The paper's findings, in the order of its Sec. VI.
FINDINGS = (
    Finding("exploring more (gamma 0.7 -> 0) raises success", RowKey.mvp(0.0), RowKey.mvp(0.7), "success"),
    Finding("... at a cost in time per pick", RowKey.mvp(0.0), RowKey.mvp(0.7), "time"),
    Finding("MPPH peaks between the extremes: gamma = 0.2 above gamma = 0", RowKey.mvp(0.2), RowKey.mvp(0.0), "mpph"),
    Finding("... and above gamma = 0.7", RowKey.mvp(0.2), RowKey.mvp(0.7), "mpph"),
    Finding("MVP (gamma = 0.2) succeeds more often than single view", RowKey.mvp(0.2), RowKey.single_view(),
            "success"),
    Finding("MVP (gamma = 0.2) picks more per hour than single view", RowKey.mvp(0.2), RowKey.single_view(), "mpph"),
    Finding("MVP (gamma = 0) succeeds more often than no exploration", RowKey.mvp(0.0), RowKey.no_exploration(),
            "success"),
    Finding("fixed data collection (50 views) succeeds more often than single view", RowKey.fixed(50),
            RowKey.single_view(), "success"),
    Finding("MVP (gamma = 0.2) succeeds more often than fixed data collection (50 views)", RowKey.mvp(0.2),
            RowKey.fixed(50), "success"),
    Finding("... with fewer viewpoints", RowKey.mvp(0.2), RowKey.fixed(50), "viewpoints"),
    Finding("... in less time per pick", RowKey.mvp(0.2), RowKey.fixed(50), "time"),
    Finding("time per pick rises with the objects in the bin (1 -> 20, all MVP rows)", None, None, "time_rise"),
)


def verdict(ours: Estimate, paper: float) -> str:
    """``held``, ``not held`` or ``unresolved`` (see the module's docstring)."""
    low, high = ours.low, ours.high
    if paper > 0 and low > 0 or paper < 0 and high < 0:
        return HELD
    if paper > 0 and high < 0 or paper < 0 and low > 0 or not low <= paper <= high:
        return NOT_HELD
    return UNRESOLVED


def measure(finding: Finding, rows: dict[RowKey, list[dict]]) -> Estimate | None:
    """Our figure for ``finding`` from each row's attempt records (success in points, the time rise
    in %), with its pile-bootstrap interval; None when a row it needs is missing."""
    if finding.metric == "time_rise":
        mvp = [r for key, records in rows.items() if key.is_paper_mvp for r in records]
        if not mvp:
            return None
        _, change = clutter_slope(mvp)
        return Estimate(100 * change.value, 100 * change.low, 100 * change.high, change.piles)
    if finding.row not in rows or finding.against not in rows:
        return None
    d = paired_metric(rows[finding.row], rows[finding.against], finding.metric)
    scale = 100 if finding.metric == "success" else 1
    return Estimate(scale * d.value, scale * d.low, scale * d.high, d.piles)


def finding_rows(rows: dict[RowKey, list[dict]]) -> list[dict]:
    """Each finding whose rows are present: the claim, the paper's figure, ours, its interval, the
    piles and the verdict."""
    out = []
    for finding in FINDINGS:
        ours = measure(finding, rows)
        if ours is None or ours.piles == 0:
            continue
        unit = "%" if finding.metric == "time_rise" else METRICS[finding.metric][1]
        paper = finding.paper()
        out.append({"claim": finding.claim, "unit": unit, "paper": paper, "ours": ours.value, "ci95_low": ours.low,
                    "ci95_high": ours.high, "piles": ours.piles, "verdict": verdict(ours, paper)})
    return out
