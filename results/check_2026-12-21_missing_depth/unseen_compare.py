"""MVP + push with and without the grasp where the depth goes missing, piles 0-5, from one sweep's
records: per row the attempts, success, objects delivered (paired over piles, pile-bootstrap 95 %
interval), MPPH, the grasps from missing depth and their successes, the reaches with no cell to
pick, the pushes (and those at a blob of missing depth), collisions, and the objects delivered per
pile; and where each pile's records first part (the side's attempt there should be its first
grasp or push from missing depth: the code is otherwise the same).

    python unseen_compare.py <report folder>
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

SIDE, BASE = "MVP, gamma = 0.2 + push + missing depth", "MVP, gamma = 0.2 + push"


def load(*folders):
    """Each row of the report folders' archives (``report.find_runs``): its attempts and piles, by label."""
    return {run.label: {"attempts": run.records, "piles": run.piles}
            for folder in folders for run in find_runs(Path(folder) / "records.jsonl.gz")}


def step(r):
    g = r.get("grasp")
    return r["reason"], None if g is None else tuple(round(v, 4) for v in g["center_xyz"])


def unseen(r):
    return r.get("source") == "missing_depth" or (r["reason"] == "pushed" and "pregrasp_z_m" in r["push"])


rows = load(sys.argv[1])
cell = lambda e, k=100: f"{k * e.value:+.1f} ({k * e.low:+.1f} to {k * e.high:+.1f})"  # noqa: E731
print("| row | attempts | success (%) | delivered (%) | MPPH | grasps from missing depth (succeeded) | no cell "
      "| pushes (at missing depth) | collisions | delivered per pile |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|")
for row in (BASE, SIDE):
    a, p = rows[row]["attempts"], rows[row]["piles"]
    grasps = [r for r in a if r["reason"] != "pushed"]
    blind = [r for r in grasps if r.get("source") == "missing_depth"]
    pushes = [r for r in a if r["reason"] == "pushed"]
    m = summarize(a)
    per_pile = ", ".join(str(q["picked"]) for q in sorted(p, key=lambda q: int(q["pile"])))
    print(f"| {row} | {m['attempts']} | {100 * m['success_rate']:.1f} | "
          f"{100 * pooled_ratio(cleared_counts(a, p)).value:.1f} | {m['mpph']:.0f} | "
          f"{len(blind)} ({sum(bool(r['success']) for r in blind)}) | {sum(r['reason'] == 'no_grasp' for r in grasps)} | "
          f"{len(pushes)} ({sum(map(unseen, pushes))}) | {sum(r['reason'] == 'collision' for r in grasps)} | {per_pile} |")
o, b = rows[SIDE], rows[BASE]
s = paired_metric(o["attempts"], b["attempts"], "success")
c = paired_ratio_difference(cleared_counts(o["attempts"], o["piles"]), cleared_counts(b["attempts"], b["piles"]))
print(f"\nPaired over the piles (with minus without): success per attempt {cell(s)} points, "
      f"objects delivered {cell(c)} points.")
print("\nWhere each pile first parts (attempt index; the side's record there):")
for pile in sorted({r["pile"] for r in o["attempts"]}, key=int):
    x = sorted((r for r in o["attempts"] if r["pile"] == pile), key=lambda r: r["attempt"])
    y = sorted((r for r in b["attempts"] if r["pile"] == pile), key=lambda r: r["attempt"])
    k = next((i for i, (u, v) in enumerate(zip(x, y)) if step(u) != step(v)), min(len(x), len(y)))
    at = x[k] if k < len(x) else None
    print(f"  pile {pile}: {k} of {len(y)} alike" + ("" if at is None else
          f"; then: {at['reason']}, {'from missing depth' if unseen(at) else 'not from missing depth'}"))
