"""The tables of this folder's README from its trials: python analysis.py (in this folder)."""

import collections
import gzip
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
CONDITIONS = ["base", "noise", "give", "d20", "d20g", "m10g", "d20gm", "g30", "slow"]


def load(name):
    with gzip.open(HERE / name / "trials.jsonl.gz", "rt") as f:
        return {(r["pile"], r["trial"]): r for r in map(json.loads, f)}


def tips_only(r):
    span = r["at_close"]["depth_span_m"]
    return span is not None and span[0] > 0.008


def conditions_table():
    base = load("base")
    print("| condition | trials | success | missed | dropped | other | held by the tips' last 2 mm only "
          "| discordant with base (base only / this only) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for name in CONDITIONS:
        d = load(name)
        keys = sorted(set(d) & set(base))
        for k in keys:  # the same ground-truth grasp in every condition
            assert d[k]["object"] == base[k]["object"] and d[k]["grasp"] == base[k]["grasp"], (name, k)
        n, s = len(keys), sum(d[k]["success"] for k in keys)
        why = collections.Counter(d[k]["reason"] for k in keys)
        lost = sum(base[k]["success"] and not d[k]["success"] for k in keys)
        won = sum(d[k]["success"] and not base[k]["success"] for k in keys)
        print(f"| {name} | {n} | {s} ({100 * s / n:.1f} %) | {why['missed']} | {why['dropped']} "
              f"| {n - s - why['missed'] - why['dropped']} | {sum(tips_only(d[k]) for k in keys)} | {lost} / {won} |")


def raise_table(name="base"):
    records = list(load(name).values())
    bands = [("0", -1.0, 0.0005), ("0.05-0.5 cm", 0.0005, 0.005), ("0.5-1 cm", 0.005, 0.01), ("> 1 cm", 0.01, 1.0)]
    print(f"\n| {name}: raised | trials | success | missed | dropped |")
    print("|---|---:|---:|---:|---:|")
    for label, lo, hi in bands:  # (lo, hi]
        group = [r for r in records if lo < r["raised_m"] <= hi]
        why = collections.Counter(r["reason"] for r in group)
        s = why["success"]
        print(f"| {label} | {len(group)} | {s} ({100 * s / max(1, len(group)):.0f} %) | {why['missed']} | {why['dropped']} |")
    held = [r for r in records if r["at_close"]["depth_span_m"] is not None]
    tips = [r for r in held if tips_only(r)]
    deep = [r for r in held if not tips_only(r)]
    dropped = [r for r in records if r["reason"] == "dropped"]
    median = lambda v: sorted(v)[len(v) // 2]  # noqa: E731
    print(f"\nheld by both fingers at the close: {len(held)}; by the tips' last 2 mm only: {len(tips)} "
          f"({sum(r['success'] for r in tips)} succeeded), deeper: {len(deep)} ({sum(r['success'] for r in deep)})")
    print(f"dropped: {len(dropped)}, lost in {dict(collections.Counter(r['lost_in'] for r in dropped))}, "
          f"median TCP acceleration at the loss {median([r['accel_at_loss_mps2'] for r in dropped])} m/s^2, "
          f"median turn in the hand {median([r['turn_deg'] for r in dropped])} deg; the successes' median peak "
          f"acceleration {median([r['peak_accel_mps2'] for r in records if r['success']])} m/s^2")


def depth_table():
    """Success against how far below the object's top the fingertips went (the asked depth, plus the
    fingertips' 9.5 mm below the TCP, less the raise), over every condition but g30."""
    asked = {"d20": 0.02, "d20g": 0.02, "d20gm": 0.02}
    rows = [(asked.get(c, 0.01) + 0.0095 - r["raised_m"], r) for c in CONDITIONS if c != "g30"
            for r in load(c).values()]
    print("\n| fingertips below the top | trials | success |")
    print("|---|---:|---:|")
    for lo, hi in [(-1.0, 0.01), (0.01, 0.015), (0.015, 0.019), (0.019, 0.0196), (0.0196, 0.025), (0.025, 1.0)]:
        group = [r for t, r in rows if lo < t <= hi]
        s = sum(r["success"] for r in group)
        label = f"{max(lo, 0) * 100:.1f}-{min(hi, 0.05) * 100:.1f} cm"
        print(f"| {label} | {len(group)} | {s} ({100 * s / max(1, len(group)):.0f} %) |")


if __name__ == "__main__":
    conditions_table()
    raise_table("base")
    depth_table()
