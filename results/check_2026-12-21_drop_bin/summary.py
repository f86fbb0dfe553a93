"""Each side's rows on piles 0-5: success per attempt, MPPH, objects delivered, valid but failed
(all, and of the grasps executed as planned), the attempts made fully open and how many held.

    python summary.py pick_full pick_steps pick_none
"""
import sys

from compare import full_opening, load, valid_failed

from mvp_tasks.experiment.metrics import diagnose
from mvp_tasks.experiment.statistics import cleared_counts, pile_picks_per_hour, pooled_ratio

print("| row | side | success (%) | MPPH | delivered (%) | valid but failed (%) | ... of those executable (%) "
      "| fully open (held) |")
print("|---|---|---:|---:|---:|---:|---:|---:|")
sides = {side: load(side) for side in sys.argv[1:]}
for row in sides[sys.argv[1]]:
    for side, rows in sides.items():
        a, p = rows[row]["attempts"], rows[row]["piles"]
        d = diagnose(a)
        success = 100 * d["reason_share"]["success"]
        picks, hours = map(sum, zip(*pile_picks_per_hour(a).values()))
        delivered = 100 * pooled_ratio(cleared_counts(a, p)).value
        vf = valid_failed(a)
        assert abs(100 * sum(k for k, _ in vf.values()) / sum(n for _, n in vf.values())
                   - 100 * d["valid_but_failed"]) < 1e-9
        full, n, held = full_opening(a)
        print(f"| {row} | {side.split('_')[-1]} | {success:.1f} | {picks / hours:.0f} | {delivered:.1f} | "
              f"{100 * d['valid_but_failed']:.1f} | {100 * d['executable_valid_but_failed']:.1f} | {full} of {n} ({held}) |")
