"""Each side's rows against the default's (``pick_full``), paired over piles 0-5: success per
attempt, objects delivered, valid-but-failed, and MPPH, with the pile-bootstrap 95 % interval.

    python compare.py pick_full pick_none pick_steps
"""
import collections
import gzip
import json
import sys

from mvp_tasks.experiment.statistics import (cleared_counts, paired_metric, paired_ratio_difference)


def load(side):
    rows = collections.defaultdict(lambda: {"attempts": [], "piles": []})
    with gzip.open(f"{side}/records.jsonl.gz", "rt") as f:
        for line in f:
            r = json.loads(line)
            if r["record"] == "attempt":
                rows[r["row"]]["attempts"].append(r)
            elif r["record"] == "pile":
                rows[r["row"]]["piles"].append(r)
    return rows


def valid_failed(attempts):
    """Per pile: (valid grasps that failed, valid grasps), of the judged executed grasps."""
    counts = collections.defaultdict(lambda: [0, 0])
    for r in attempts:
        if r.get("grasp_valid") and r["reason"] != "no_grasp":
            counts[int(r["pile"])][0] += not r["success"]
            counts[int(r["pile"])][1] += 1
    return {p: tuple(c) for p, c in counts.items()}


def full_opening(attempts):
    n = [r for r in attempts if r["reason"] != "no_grasp"]
    full = [r for r in n if r["opening_m"] >= 0.0799]
    return len(full), len(n), sum(r["success"] for r in full)


if __name__ == "__main__":
    base = load(sys.argv[1])
    for side in sys.argv[2:]:
        other = load(side)
        print(f"## {side} minus {sys.argv[1]} (points; MPPH in picks per hour)\n")
        print("| row | success | delivered | valid but failed | MPPH | fully open (side / default) |")
        print("|---|---:|---:|---:|---:|---:|")
        for row, b in base.items():
            o = other[row]
            s = paired_metric(o["attempts"], b["attempts"], "success")
            c = paired_ratio_difference(cleared_counts(o["attempts"], o["piles"]),
                                        cleared_counts(b["attempts"], b["piles"]))
            v = paired_ratio_difference(valid_failed(o["attempts"]), valid_failed(b["attempts"]))
            m = paired_metric(o["attempts"], b["attempts"], "mpph")
            fo, fb = full_opening(o["attempts"]), full_opening(b["attempts"])
            cell = lambda e, k=100: f"{k * e.value:+.1f} ({k * e.low:+.1f} to {k * e.high:+.1f})"  # noqa: E731
            print(f"| {row} | {cell(s)} | {cell(c)} | {cell(v)} | {cell(m, 1)} | {fo[0]}/{fo[1]} ({fo[2]} held) ; "
                  f"{fb[0]}/{fb[1]} ({fb[2]} held) |")
        print()
