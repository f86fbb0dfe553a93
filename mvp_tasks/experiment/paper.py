"""The paper's Table II (Morrison et al. 2019, real Panda, 20-object piles), row by row, to print
beside ours: success rate, mean time per pick, MPPH and mean viewpoints."""

from __future__ import annotations

from dataclasses import dataclass

from mvp_tasks.experiment.rows import RowKey


@dataclass(frozen=True)
class PaperRow:
    """One column of the paper's Table II: attempts, success (%), mean time per pick (s), MPPH, viewpoints."""

    attempts: int
    success_pct: float
    time_s: float
    mpph: float
    viewpoints: float


_GAMMAS = (0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7)
_MVP = zip(_GAMMAS, (174, 175, 178, 171, 181, 182, 179, 189, 188), (80, 80, 79, 79, 77, 77, 75, 74, 74),
           (10.5, 10.2, 9.8, 9.2, 9.0, 9.1, 9.0, 9.1, 9.1), (273, 282, 288, 308, 307, 305, 299, 292, 292),
           (44, 43, 39, 36, 35, 35, 35, 35, 35))

#: The paper's Table II by row; the oracle and grid-map rows are this project's and have none.
PAPER_TABLE_II: dict[RowKey, PaperRow] = {
    **{RowKey.mvp(g): PaperRow(n, s, t, m, v) for g, n, s, t, m, v in _MVP},
    RowKey.single_view(): PaperRow(196, 68, 8.8, 281, 1),
    RowKey.no_exploration(): PaperRow(187, 74, 9.1, 293, 35),
    RowKey.fixed(25): PaperRow(137, 73, 11.4, 230, 25),
    RowKey.fixed(50): PaperRow(125, 78, 11.4, 245, 50),
}
