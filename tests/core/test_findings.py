"""The paper's findings against ours: the paper's figures, our paired figures and the verdicts."""

from __future__ import annotations

import pytest

from mvp_tasks.experiment.findings import (
    FINDINGS,
    HELD,
    NOT_HELD,
    UNRESOLVED,
    finding_rows,
    verdict,
)
from mvp_tasks.experiment.rows import RowKey
from mvp_tasks.experiment.statistics import Estimate


def _rows(key: RowKey, per_pile: list[tuple[int, int]], time_s: float = 5.0, views: int = 10) -> list[dict]:
    """Attempt records of ``key``'s row: per pile (successes, failures), each attempt ``time_s`` long."""
    records = []
    for pile, (k, f) in enumerate(per_pile):
        for a, ok in enumerate([True] * k + [False] * f):
            records.append({"pile": pile, "attempt": a, "success": ok, "reason": "success" if ok else "missed",
                            "sim_time_s": time_s, "viewpoints": views, "objects_in_bin": 20 - a})
    return records


@pytest.mark.parametrize(("low", "high", "paper", "expected"), [
    (2.0, 9.0, 11.0, HELD),           # on the paper's side of zero, even short of its figure
    (-9.0, -2.0, -14.0, HELD),
    (-9.0, -2.0, 11.0, NOT_HELD),     # the other side
    (-3.0, 5.0, 11.0, NOT_HELD),      # holds zero, not the paper's figure
    (-3.0, 14.0, 11.0, UNRESOLVED),   # holds both
])
def test_the_verdict_reads_the_interval_against_zero_and_the_papers_figure(low, high, paper, expected):
    assert verdict(Estimate(0.5 * (low + high), low, high, 20), paper) == expected


def test_the_papers_figures_come_from_its_table():
    figures = {f.claim: f.paper() for f in FINDINGS}
    assert figures["MVP (gamma = 0.2) succeeds more often than single view"] == 11.0      # 79 - 68
    assert figures["MPPH peaks between the extremes: gamma = 0.2 above gamma = 0"] == 35.0  # 308 - 273
    assert figures["... with fewer viewpoints"] == -14.0                                  # 36 - 50
    assert figures["... in less time per pick"] == pytest.approx(-2.2)                    # 9.2 - 11.4
    assert figures["time per pick rises with the objects in the bin (1 -> 20, all MVP rows)"] == 20.0


def test_findings_pair_the_rows_on_their_piles_and_skip_the_ones_without_rows():
    piles = 4
    rows = {RowKey.mvp(0.2): _rows(RowKey.mvp(0.2), [(8, 2)] * piles, time_s=4.0, views=30),
            RowKey.single_view(): _rows(RowKey.single_view(), [(6, 4)] * piles, time_s=2.0, views=1)}
    found = {r["claim"]: r for r in finding_rows(rows)}
    success = found["MVP (gamma = 0.2) succeeds more often than single view"]
    assert (success["ours"], success["ci95_low"], success["ci95_high"]) == pytest.approx((20.0, 20.0, 20.0))
    assert success["piles"] == 4
    assert success["verdict"] == HELD and success["unit"] == "points"
    mpph = found["MVP (gamma = 0.2) picks more per hour than single view"]
    assert mpph["ours"] == pytest.approx(3600 * 0.8 / 4 - 3600 * 0.6 / 2) and mpph["verdict"] == NOT_HELD
    assert "... with fewer viewpoints" not in found  # no fixed data collection row
    rise = found["time per pick rises with the objects in the bin (1 -> 20, all MVP rows)"]
    assert rise["ours"] == pytest.approx(0.0, abs=1e-9)  # a flat time
    for r in rows[RowKey.mvp(0.2)]:  # longer as the bin empties: the time falls with the objects
        r["sim_time_s"] = 4.0 + 0.1 * r["attempt"]
    rise = {r["claim"]: r for r in finding_rows(rows)}[rise["claim"]]
    assert rise["ours"] < 0 and rise["verdict"] == NOT_HELD
