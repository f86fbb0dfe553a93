"""The grasps the judge calls invalid, by why they match no ground-truth grasp
(``judge.unmatched_because``), and how many of each succeeded; per row, piles 0-5.

    python misses.py pick_judge
"""
import collections
import gzip
import json
import sys

from mvp_tasks.experiment.judge import UNMATCHED_REASONS

rows = collections.defaultdict(list)
with gzip.open(f"{sys.argv[1]}/records.jsonl.gz", "rt") as f:
    for line in f:
        r = json.loads(line)
        if r["record"] == "attempt" and r.get("grasp_valid") is not None and r["reason"] not in ("no_grasp", "pushed"):
            rows[r["row"]].append(r)
print("| row | judged | invalid | succeeded of the invalid | " + " | ".join(UNMATCHED_REASONS) + " |")
print("|---|---:|---:|---:|" + "---:|" * len(UNMATCHED_REASONS))
for row, records in rows.items():
    invalid = [r for r in records if not r["grasp_valid"]]
    won = [r for r in invalid if r["success"]]
    cells = []
    for why in UNMATCHED_REASONS:
        these = [r for r in invalid if r["unmatched_because"] == why]
        cells.append(f"{sum(r['success'] for r in these)} of {len(these)}")
    print(f"| {row} | {len(records)} | {len(invalid)} | {len(won)} ({100 * len(won) / max(1, len(invalid)):.0f} %) | "
          + " | ".join(cells) + " |")
