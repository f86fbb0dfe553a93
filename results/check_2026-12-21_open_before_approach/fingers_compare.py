"""arm.open_before_approach=true (side) against false (base), piles 0-5: per row the attempts,
success, objects delivered (paired over piles, pile-bootstrap 95 % interval), MPPH, the attempts
that ended in the pre-grasp (and how many named a finger pressing on an object), the objects out
of both bins at the piles' ends, and where each pile's records first part.

    python fingers_compare.py <base report folder> <side report folder>
"""
import sys
from pathlib import Path

from mvp_tasks.experiment.metrics import summarize
from mvp_tasks.experiment.report import find_runs
from mvp_tasks.experiment.statistics import (
    cleared_counts,
    paired_metric,
    paired_ratio_difference,
    pooled_ratio,
)


def load(*folders):
    """Each row of the report folders' archives (``report.find_runs``): its attempts and piles, by label."""
    return {run.label: {"attempts": run.records, "piles": run.piles}
            for folder in folders for run in find_runs(Path(folder) / "records.jsonl.gz")}


def step(r):
    g = r.get("grasp")
    return r["reason"], None if g is None else tuple(round(v, 4) for v in g["center_xyz"])


base, side = load(sys.argv[1]), load(sys.argv[2])
cell = lambda e, k=100: f"{k * e.value:+.1f} ({k * e.low:+.1f} to {k * e.high:+.1f})"  # noqa: E731
print("| row | fingers open | attempts | success (%) | delivered (%) | MPPH | ended in the pre-grasp (a finger "
      "pressing) | out of both bins | delivered per pile |")
print("|---|---|---:|---:|---:|---:|---:|---:|---|")
for row in side:
    for name, rows in (("at the pre-grasp", base), ("before the approach", side)):
        a, p = rows[row]["attempts"], rows[row]["piles"]
        m = summarize(a)
        pre = [r for r in a if r.get("phase") == "pregrasp"]
        fingers = sum("finger pressing" in (r.get("detail") or "") for r in pre)
        out = sum(f not in ("in_bin", "delivered") for q in p for f in q["fates"].values())
        per_pile = ", ".join(str(q["picked"]) for q in sorted(p, key=lambda q: int(q["pile"])))
        print(f"| {row} | {name} | {m['attempts']} | {100 * m['success_rate']:.1f} | "
              f"{100 * pooled_ratio(cleared_counts(a, p)).value:.1f} | {m['mpph']:.0f} | {len(pre)} ({fingers}) | "
              f"{out} | {per_pile} |")
print("\n| row | success, paired (points) | delivered, paired (points) |\n|---|---:|---:|")
for row in side:
    o, b = side[row], base[row]
    s = paired_metric(o["attempts"], b["attempts"], "success")
    c = paired_ratio_difference(cleared_counts(o["attempts"], o["piles"]), cleared_counts(b["attempts"], b["piles"]))
    print(f"| {row} | {cell(s)} | {cell(c)} |")
print("\nWhere each pile first parts (attempt index, of the base's):")
for row in side:
    for pile in sorted({r["pile"] for r in side[row]["attempts"]}, key=int):
        x = sorted((r for r in side[row]["attempts"] if r["pile"] == pile), key=lambda r: r["attempt"])
        y = sorted((r for r in base[row]["attempts"] if r["pile"] == pile), key=lambda r: r["attempt"])
        k = next((i for i, (u, v) in enumerate(zip(x, y)) if step(u) != step(v)), min(len(x), len(y)))
        print(f"  {row}, pile {pile}: {k} of {len(y)} alike")
