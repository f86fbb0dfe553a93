"""The bare-cell rule's rows against HEAD's before it, piles 0-5: per row the attempts, success,
objects delivered (paired over piles, pile-bootstrap 95 % interval), MPPH, the attempts aimed at a
bare cell (the floor or a wall's top, within 5 mm), the attempts with no cell to pick, the pushes
and the objects delivered per pile; and where each pile's records first part from the base's
(the base's attempt there should be a bare aim: the code is otherwise the same).

    python bare_compare.py <side folder> [<base folder> ...]
"""
import sys
from pathlib import Path

from mvp_tasks.datatypes import HeightField
from mvp_tasks.experiment.metrics import summarize
from mvp_tasks.experiment.report import find_runs
from mvp_tasks.experiment.statistics import (
    cleared_counts,
    paired_metric,
    paired_ratio_difference,
    pooled_ratio,
)

FIELD = HeightField(bin_half_m=0.15, wall_top_m=0.05)


def load(*folders):
    """Each row of the report folders' archives (``report.find_runs``): its attempts and piles, by label."""
    return {run.label: {"attempts": run.records, "piles": run.piles}
            for folder in folders for run in find_runs(Path(folder) / "records.jsonl.gz")}


def bare(r):
    return r.get("grasp") is not None and r["reason"] not in ("no_grasp", "pushed") and bool(
        FIELD.is_bare(r["grasp"]["center_xyz"])[0])


def step(r):
    g = r.get("grasp")
    return r["reason"], None if g is None else tuple(round(v, 4) for v in g["center_xyz"])


side_dir, base_dirs = sys.argv[1], sys.argv[2:] or ["../check_2026-12-21_drop_bin/pick_drop10",
                                                     "../check_2026-12-21_drop_bin/pick_push"]
side, base = load(side_dir), load(*base_dirs)
cell = lambda e, k=100: f"{k * e.value:+.1f} ({k * e.low:+.1f} to {k * e.high:+.1f})"  # noqa: E731
print("| row | side | attempts | success (%) | delivered (%) | MPPH | bare aims | no cell | pushes | delivered per pile |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|---|")
for row in side:
    for name, rows in (("base", base), ("bare cells skipped", side)):
        a, p = rows[row]["attempts"], rows[row]["piles"]
        grasps = [r for r in a if r["reason"] != "pushed"]
        executed = [r for r in grasps if r["reason"] != "no_grasp"]
        delivered = pooled_ratio(cleared_counts(a, p)).value
        m = summarize(a)
        per_pile = ", ".join(str(q["picked"]) for q in sorted(p, key=lambda q: int(q["pile"])))
        print(f"| {row} | {name} | {m['attempts']} | {100 * m['success_rate']:.1f} | {100 * delivered:.1f} | "
              f"{m['mpph']:.0f} | {sum(map(bare, executed))} | {len(grasps) - len(executed)} | "
              f"{sum(r['reason'] == 'pushed' for r in a)} | {per_pile} |")
print("\n| row | success, paired (points) | delivered, paired (points) |\n|---|---:|---:|")
for row in side:
    o, b = side[row], base[row]
    s = paired_metric(o["attempts"], b["attempts"], "success")
    c = paired_ratio_difference(cleared_counts(o["attempts"], o["piles"]), cleared_counts(b["attempts"], b["piles"]))
    print(f"| {row} | {cell(s)} | {cell(c)} |")
print("\nWhere each pile first parts from the base (attempt index; the base's attempt there):")
for row in side:
    for pile in sorted({r["pile"] for r in side[row]["attempts"]}, key=int):
        o = sorted((r for r in side[row]["attempts"] if r["pile"] == pile), key=lambda r: r["attempt"])
        b = sorted((r for r in base[row]["attempts"] if r["pile"] == pile), key=lambda r: r["attempt"])
        k = next((i for i, (x, y) in enumerate(zip(o, b)) if step(x) != step(y)), min(len(o), len(b)))
        at = b[k] if k < len(b) else None
        print(f"  {row}, pile {pile}: {k} of {len(b)} alike" + ("" if at is None else
              f"; base then: {at['reason']}, {'bare aim' if bare(at) else 'not a bare aim'}"))
