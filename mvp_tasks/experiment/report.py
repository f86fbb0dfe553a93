"""Table II (Morrison et al. 2019) from the runs of a multirun folder: Markdown and CSV."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mvp_tasks.datatypes import PUSH_STATUSES, PUSH_WAYS
from mvp_tasks.experiment.archive import RunFiles, load_runs
from mvp_tasks.experiment.judge import UNMATCHED_REASONS
from mvp_tasks.experiment.losses import ROUTES, pile_losses
from mvp_tasks.experiment.metrics import (
    ATTEMPT_REASONS,
    CAPPED_DESCENT_SHARE,
    EDGE_XY_M,
    LOW_VIEW_Z_M,
    NEAR_WALL_M,
    diagnose,
    reach_statistics,
    summarize,
)
from mvp_tasks.experiment.paper import PAPER_TABLE_II
from mvp_tasks.experiment.records import NO_GRASP, PUSHED, is_grasp_attempt
from mvp_tasks.experiment.rows import RowKey
from mvp_tasks.experiment.statistics import (
    cleared_counts,
    success_rate,
)
from mvp_tasks.fates import LIES, OUT_OF_BOTH
from mvp_tasks.objects.model import MATERIALS


@dataclass
class Run:
    """One configuration's results: its row (``key``) and, for display, the row's ``label``."""

    path: Path
    key: RowKey
    controller: dict
    records: list[dict]
    piles: list[dict]
    label: str = ""  #: the row's name in the tables and figures; "": ``key.label``

    def __post_init__(self) -> None:
        self.label = self.label or self.key.label

    @property
    def sort_key(self) -> tuple:
        return self.key.sort_key

    @property
    def summary(self) -> dict:
        return summarize(self.records)


#: Config entries in which the shards of one row may differ: which piles they ran, and where.
SHARD_FIELDS = ("experiment.piles", "experiment.pile_start", "output_dir")


def _flatten(config: dict, prefix: str = "") -> dict:
    flat = {}
    for key, value in config.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(_flatten(value, f"{name}."))
        else:
            flat[name] = value
    return flat


def merge_shards(runs: list[Run], configs: list[dict]) -> list[Run]:
    """One run per row: the runs that share a row (``Run.key``) are shards of it, merged pile by pile.

    Shards must agree on every config entry but ``SHARD_FIELDS`` and must not hold the same pile
    twice; otherwise this raises ``ValueError`` naming the runs and what differs.
    """
    groups: dict[RowKey, list[int]] = {}
    for i, run in enumerate(runs):
        groups.setdefault(run.key, []).append(i)
    merged = []
    for members in groups.values():
        if len(members) == 1:
            merged.append(runs[members[0]])
            continue
        first = runs[members[0]]
        label = first.label
        flats = [{k: v for k, v in _flatten(configs[i]).items() if k not in SHARD_FIELDS} for i in members]
        differ = sorted(k for k in set().union(*flats) if len({repr(f.get(k)) for f in flats}) > 1)
        paths = [str(runs[i].path) for i in members]
        if differ:
            raise ValueError(f"runs {paths} are the same row {label!r} but differ in {differ}: report them apart "
                             f"(each a shard must agree on everything but {list(SHARD_FIELDS)})")
        seen: dict[int, str] = {}
        for i in members:
            for pile in {r["pile"] for r in runs[i].records} | {p["pile"] for p in runs[i].piles}:
                if pile in seen:
                    raise ValueError(f"row {label!r}: pile {pile} is in both {seen[pile]} and {runs[i].path}")
                seen[pile] = str(runs[i].path)
        records = sorted((r for i in members for r in runs[i].records), key=lambda r: (r["pile"], r["attempt"]))
        piles = sorted((p for i in members for p in runs[i].piles), key=lambda p: p["pile"])
        merged.append(Run(first.path.parent, first.key, first.controller, records, piles, first.label))
    return sorted(merged, key=lambda r: r.sort_key)


def find_runs(source: Path) -> list[Run]:
    """Every row of a multirun folder (the folders under it holding a results.jsonl with at least
    one attempt) or of an archive (``records.jsonl.gz``, :mod:`.archive`), the shards of a row
    merged (``merge_shards``), sorted as in Table II."""
    return rows_of(load_runs(source))


def rows_of(files: list[RunFiles]) -> list[Run]:
    """The Table II rows of runs already read (:func:`~.archive.load_runs`), as :func:`find_runs`."""
    runs = []
    for run in files:
        runs.append(Run(run.path, RowKey.of(run.config), run.config.get("controller", {}), run.records, run.piles))
    return merge_shards(runs, [run.config for run in files])


COLUMNS = ("configuration", "success_rate_pct", "pile_ci95_pct", "success_ci95_pct", "mean_time_s", "mpph",
           "mpph_ci95", "mean_viewpoints", "attempts", "piles", "objects_cleared_pct", NO_GRASP)
DIAGNOSTIC_COLUMNS = (*(f"{reason}_pct" for reason in ATTEMPT_REASONS), "collision_near_wall_pct",
                      "collision_far_from_wall_pct", "near_wall_pct", "aimed_at_floor_pct", "judged",
                      "grasp_valid_pct", "valid_but_failed_pct", "executable_valid_but_failed_pct",
                      "invalid_but_succeeded_pct", "executable_pct",
                      "executable_success_pct")


def _pct(value: float) -> float:
    return 100.0 * value


def diagnostic_rows(runs: list[Run]) -> list[dict]:
    """Per run: why its attempts ended (``metrics.diagnose``), in percent."""
    rows = []
    for run in runs:
        d = diagnose(run.records)
        row = {f"{reason}_pct": _pct(share) for reason, share in d["reason_share"].items()}
        row.update(collision_near_wall_pct=_pct(d["collision_near_wall"]),
                   collision_far_from_wall_pct=_pct(d["collision_far_from_wall"]),
                   near_wall_pct=_pct(d["near_wall_share"]), aimed_at_floor_pct=_pct(d["aimed_at_floor"]),
                   judged=d["judged"], grasp_valid_pct=_pct(d["grasp_valid"]),
                   valid_but_failed_pct=_pct(d["valid_but_failed"]),
                   executable_valid_but_failed_pct=_pct(d["executable_valid_but_failed"]),
                   invalid_but_succeeded_pct=_pct(d["invalid_but_succeeded"]), executable_pct=_pct(d["executable_share"]),
                   executable_success_pct=_pct(d["executable_success"]))
        rows.append(row)
    return rows


def _fmt(value: float) -> str:
    return "-" if value != value else f"{value:.0f}"


def share_pct(count: int, total: int) -> str:
    """``count`` of ``total`` in whole percent, "-" when there is no total."""
    return _fmt(100 * count / total) if total else "-"


def objects_cleared_pct(run: Run) -> float:
    """Objects delivered to the drop bin (``statistics.cleared_counts``) in percent of the objects
    the finished piles started with."""
    counts = cleared_counts(run.records, run.piles).values()
    objects = sum(n for _, n in counts)
    return 100.0 * sum(k for k, _ in counts) / objects if objects else float("nan")


def table_rows(runs: list[Run]) -> list[dict]:
    rows = []
    for run in runs:
        s = run.summary
        lo, hi = s["success_rate_ci95"]
        mlo, mhi = s["mpph_ci95"]
        pile = success_rate(run.records)
        rows.append({
            "configuration": run.label,
            "success_rate_pct": 100 * s["success_rate"],
            "pile_ci95_pct": f"{100 * pile.low:.0f}-{100 * pile.high:.0f}" if pile.piles else "-",
            "success_ci95_pct": f"{100 * lo:.0f}-{100 * hi:.0f}",
            "mean_time_s": s["mean_time_s"],
            "mpph": s["mpph"],
            "mpph_ci95": f"{mlo:.0f}-{mhi:.0f}",
            "mean_viewpoints": s["mean_viewpoints"],
            "attempts": s["attempts"],
            "piles": s["piles"],
            "objects_cleared_pct": objects_cleared_pct(run),
            NO_GRASP: s[NO_GRASP],
        })
    return rows


FATE_COLUMNS = ("configuration", "piles", "objects", "successes", "delivered", "in_bin", "out_of_both",
                *(str(f) for f in OUT_OF_BOTH))


def fate_rows(runs: list[Run]) -> list[dict]:
    """Per row, where the objects of its finished piles ended (``fates``): delivered, in the pick
    bin, out of both, and where those are (None for a row whose piles were recorded before fates
    were: their piles hold only the two bins' counts), beside the successful attempts. The fates
    decide where an object is: one hanging on the robot over the pick bin is in the bin's count
    (``objects_left``) but on the robot."""
    rows = []
    for run in runs:
        finished = {p["pile"] for p in run.piles}
        objects = sum(p["objects"] for p in run.piles)
        delivered = sum(p["fate_counts"]["delivered"] if "fate_counts" in p else p["picked"] for p in run.piles)
        in_bin = sum(p["fate_counts"]["in_bin"] if "fate_counts" in p else p["objects_left"] for p in run.piles)
        row = {"configuration": run.label, "piles": len(run.piles), "objects": objects,
               "successes": sum(bool(r["success"]) for r in run.records if r["pile"] in finished),
               "delivered": delivered, "in_bin": in_bin, "out_of_both": objects - delivered - in_bin}
        known = bool(run.piles) and all("fate_counts" in p for p in run.piles)
        row.update({str(f): sum(p["fate_counts"][f] for p in run.piles) if known else None for f in OUT_OF_BOTH})
        rows.append(row)
    return rows


def _fate_lines(runs: list[Run]) -> list[str]:
    lines = ["", "**Where the objects ended** (the finished piles' objects at their end: delivered to the drop "
             "bin, still in the pick bin, or out of both, and where; successes: attempts that delivered):", "",
             "| Configuration | Piles | Objects | Successes | Delivered | In the pick bin | Out of both | "
             + " | ".join(str(f).replace("_", " ") for f in OUT_OF_BOTH) + " |",
             "|---|" + "---:|" * (6 + len(OUT_OF_BOTH))]
    for r in fate_rows(runs):
        cells = [r[k] for k in FATE_COLUMNS[1:]]
        lines.append(f"| {r['configuration']} | " + " | ".join("-" if c is None else str(c) for c in cells) + " |")
    return lines


def left_rows(runs: list[Run]) -> list[dict]:
    """Per row whose piles record what they left (``leftovers``): the objects left in the bin, how
    many lie each way (``fates.Lie``), how many an executable candidate covered, and by kind. An
    object the pile recorded as left but whose fate is elsewhere (on the robot over the bin) is
    not left in the bin."""
    rows = []
    for run in runs:
        if not run.piles or not all("left" in p for p in run.piles):
            continue
        left = [o for p in run.piles for name, o in p["left"].items()
                if p.get("fates", {}).get(name, "in_bin") == "in_bin"]
        kinds: dict[str, int] = {}
        for o in left:
            kinds[o["kind"]] = kinds.get(o["kind"], 0) + 1
        rows.append({"configuration": run.label, "left": len(left),
                     **{lie: sum(o["lies"] == lie for o in left) for lie in LIES},
                     "covered": sum(bool(o["covered"]) for o in left),
                     "kinds": dict(sorted(kinds.items(), key=lambda kv: (-kv[1], kv[0])))})
    return rows


def _left_lines(runs: list[Run]) -> list[str]:
    rows = left_rows(runs)
    if not rows:
        return []
    lines = ["", "**What is left in the pick bin** (objects at the piles' ends, by how they lie: within 1 cm of two "
             "walls, of one, under another object, off the floor on another, under 2 cm tall, or free; covered: the "
             "last reach's map held a candidate over it that the hand could execute):", "",
             "| Configuration | Left | " + " | ".join(lie.replace("_", " ") for lie in LIES) + " | Covered | Kinds |",
             "|---|---:|" + "---:|" * (len(LIES) + 1) + "---|"]
    for r in rows:
        kinds = ", ".join(f"{kind} {n}" for kind, n in r["kinds"].items()) or "-"
        lines.append(f"| {r['configuration']} | {r['left']} | " + " | ".join(str(r[lie]) for lie in LIES)
                     + f" | {r['covered']} | {kinds} |")
    return lines


def material_rows(runs: list[Run]) -> list[dict]:
    """Per row whose piles record their objects' materials, and per material present: the attempts
    aimed at an object of it (``target_object``), their successes and, of the judged ones, how many
    matched a ground-truth grasp (``valid``), and its objects in the finished piles and how many
    were delivered (``fates``)."""
    rows = []
    for run in runs:
        if not run.piles or not all("materials" in p and "fates" in p for p in run.piles):
            continue
        of_pile = {p["pile"]: p["materials"] for p in run.piles}
        for material in MATERIALS:
            aimed = [r for r in run.records if r["pile"] in of_pile and is_grasp_attempt(r)
                     and of_pile[r["pile"]].get(r.get("target_object")) == material]
            objects = [f for p in run.piles for name, f in p["fates"].items() if p["materials"].get(name) == material]
            judged = [r for r in aimed if r.get("grasp_valid") is not None]
            if aimed or objects:
                rows.append({"configuration": run.label, "material": material, "attempts": len(aimed),
                             "successes": sum(bool(r["success"]) for r in aimed), "judged": len(judged),
                             "valid": sum(bool(r["grasp_valid"]) for r in judged), "objects": len(objects),
                             "delivered": sum(f == "delivered" for f in objects)})
    return rows


def _material_lines(runs: list[Run]) -> list[str]:
    rows = material_rows(runs)
    if not rows:
        return []
    lines = ["", "**By material** (attempts aimed at an object of each material, by the object under the grasp's "
             "centre, the share of the judged ones that match a ground-truth grasp, and the objects of each material "
             "delivered by the piles' ends):", "",
             "| Configuration | Material | Attempts | Success (%) | Valid (%) | Objects | Delivered (%) |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        success, valid = share_pct(r["successes"], r["attempts"]), share_pct(r["valid"], r["judged"])
        delivered = share_pct(r["delivered"], r["objects"])
        lines.append(f"| {r['configuration']} | {r['material']} | {r['attempts']} | {success} | {valid} | "
                     f"{r['objects']} | {delivered} |")
    return lines


def judge_miss_rows(runs: list[Run]) -> list[dict]:
    """Per row whose judged records say why an invalid grasp matched no ground-truth grasp
    (``unmatched_because``): the invalid grasps, and by each reason
    (``judge.UNMATCHED_REASONS``) how many there were (``<reason>``) and succeeded
    (``<reason>_succeeded``)."""
    rows = []
    for run in runs:
        invalid = [r for r in run.records if is_grasp_attempt(r) and r.get("grasp_valid") is False]
        if not invalid or any("unmatched_because" not in r for r in invalid):
            continue
        row = {"configuration": run.label, "invalid": len(invalid),
               "succeeded": sum(bool(r["success"]) for r in invalid)}
        for why in UNMATCHED_REASONS:
            these = [r for r in invalid if r["unmatched_because"] == why]
            row[why], row[f"{why}_succeeded"] = len(these), sum(bool(r["success"]) for r in these)
        rows.append(row)
    return rows


def _judge_miss_lines(runs: list[Run]) -> list[str]:
    rows = judge_miss_rows(runs)
    if not rows:
        return []
    lines = ["", "**Why grasps were judged invalid** (the first that holds: no object under the centre; that "
             "object has no ground-truth grasp; none within 1 cm; none of those at the angle; none of those fits "
             "the opening; each cell: succeeded of all):", "",
             "| Configuration | Invalid | Succeeded | " + " | ".join(w.replace("_", " ") for w in UNMATCHED_REASONS)
             + " |", "|---|---:|---:|" + "---:|" * len(UNMATCHED_REASONS)]
    for r in rows:
        cells = [f"{r[f'{w}_succeeded']} of {r[w]}" for w in UNMATCHED_REASONS]
        lines.append(f"| {r['configuration']} | {r['invalid']} | {r['succeeded']} | " + " | ".join(cells) + " |")
    return lines


def push_rows(runs: list[Run]) -> list[dict]:
    """Per row that pushed (``experiment.recovery=push``): its pushes, how they ended and why they
    went the way they went, how far their target moved (median), their mean time, and the grasp
    attempts that came right after one, with their successes."""
    rows = []
    for run in runs:
        records = sorted(run.records, key=lambda r: (r["pile"], r["attempt"]))
        pushes = [r for r in records if r["reason"] == PUSHED]
        if not pushes:
            continue
        after = [b for a, b in zip(records, records[1:]) if a["reason"] == PUSHED and b["pile"] == a["pile"]
                 and is_grasp_attempt(b)]
        moved = [r["push"]["target_moved_m"] for r in pushes if r["push"].get("target_moved_m") is not None]
        rows.append({"configuration": run.label, "pushes": len(pushes),
                     **{f"push_{status}": sum(r["push"]["status"] == status for r in pushes) for status in PUSH_STATUSES},
                     **{f"push_{why}": sum(r["push"]["why"] == why for r in pushes) for why in PUSH_WAYS},
                     "target_moved_cm": 100 * float(np.median(moved)) if moved else float("nan"),
                     "push_time_s": float(np.mean([r["push"]["time_s"] for r in pushes])),
                     "attempts_after": len(after), "successes_after": sum(bool(r["success"]) for r in after)})
    return rows


def _push_lines(runs: list[Run]) -> list[str]:
    rows = push_rows(runs)
    if not rows:
        return []
    lines = ["", "**Pushes** (beyond the paper: made instead of a grasp the hand could not execute, or after two "
             "failures in one place; not attempts, their time counted in the next attempt's; moved: the median "
             "distance the object under the push travelled; after: the grasp attempts right after a push):", "",
             "| Configuration | Pushes | " + " | ".join(PUSH_STATUSES) + " | " + " | ".join(PUSH_WAYS)
             + " | Moved (cm) | Time (s) | Attempts after | Success after (%) |",
             "|---|---:|" + "---:|" * (len(PUSH_STATUSES) + len(PUSH_WAYS) + 4)]
    for r in rows:
        success = share_pct(r["successes_after"], r["attempts_after"])
        lines.append(f"| {r['configuration']} | {r['pushes']} | "
                     + " | ".join(str(r[f"push_{k}"]) for k in (*PUSH_STATUSES, *PUSH_WAYS))
                     + f" | {r['target_moved_cm']:.1f} | {r['push_time_s']:.1f} | {r['attempts_after']} | {success} |")
    return lines


def unseen_rows(runs: list[Run]) -> list[dict]:
    """Per row that grasped where the depth went missing (``experiment.grasp_missing_depth``): those
    attempts, how many the hand could execute and succeeded, and what lay under their centres: an
    object of each material (``target_object``, by the pile's ``materials``) or nothing."""
    rows = []
    for run in runs:
        unseen = [r for r in run.records if is_grasp_attempt(r) and r.get("source") == "missing_depth"]
        if not unseen:
            continue
        of_pile = {p["pile"]: p.get("materials", {}) for p in run.piles}
        under = [of_pile.get(r["pile"], {}).get(r.get("target_object"), "nothing") for r in unseen]
        rows.append({"configuration": run.label, "attempts": len(unseen),
                     "executable": sum(bool(r.get("executable")) for r in unseen),
                     "successes": sum(bool(r["success"]) for r in unseen),
                     **{f"on_{m}": under.count(m) for m in (*MATERIALS, "nothing")}})
    return rows


def _unseen_lines(runs: list[Run]) -> list[str]:
    rows = unseen_rows(runs)
    if not rows:
        return []
    lines = ["", "**Grasps where the depth went missing** (beyond the paper: with no cell to pick, or none the "
             "hand can execute, a blob of the floor where the camera's rays kept coming back invalid, grasped "
             "blind; what lay under the grasp's centre):", "",
             "| Configuration | Attempts | Executable | Success (%) | " + " | ".join(f"on {m}" for m in MATERIALS)
             + " | on nothing |", "|---|---:|---:|---:|" + "---:|" * (len(MATERIALS) + 1)]
    for r in rows:
        lines.append(f"| {r['configuration']} | {r['attempts']} | {r['executable']} | "
                     f"{share_pct(r['successes'], r['attempts'])} | "
                     + " | ".join(str(r[f"on_{m}"]) for m in (*MATERIALS, "nothing")) + " |")
    return lines


def loss_rows(runs: list[Run]) -> list[dict]:
    """Per row whose records trace every move (``moved``): the objects its finished piles ended
    with out of both bins, by how they left the bins (``losses.Route``), and how many of them were
    on the robot on the way."""
    rows = []
    for run in runs:
        by_pile: dict[int, list[dict]] = {}
        for r in sorted(run.records, key=lambda r: (r["pile"], r["attempt"])):
            by_pile.setdefault(r["pile"], []).append(r)
        traced = [pile_losses(p, by_pile.get(p["pile"], [])) for p in run.piles]
        if not traced or any(t is None for t in traced):
            continue
        lost = [o for t in traced for o in t.values()]
        rows.append({"configuration": run.label, "out_of_both": len(lost),
                     **{route: sum(o["route"] == route for o in lost) for route in ROUTES},
                     "via_robot": sum(o["via_robot"] for o in lost)})
    return rows


def _loss_lines(runs: list[Run]) -> list[str]:
    rows = loss_rows(runs)
    if not rows:
        return []
    lines = ["", "**How the objects out of both bins left them** (each traced to the last attempt that took it out "
             "of a bin: out of the drop bin after its delivery, pushed, the hand's own object stuck on the fingers "
             "or dropped, another object carried along after the close or knocked out before it; via the robot: it "
             "hung on the robot on the way):", "",
             "| Configuration | Out of both | " + " | ".join(r.replace("_", " ") for r in ROUTES) + " | Via the robot |",
             "|---|---:|" + "---:|" * (len(ROUTES) + 1)]
    for r in rows:
        lines.append(f"| {r['configuration']} | {r['out_of_both']} | " + " | ".join(str(r[k]) for k in ROUTES)
                     + f" | {r['via_robot']} |")
    return lines


def cost_rows(runs: list[Run]) -> list[dict]:
    """Per row, what its attempts cost the machines that ran them: the wall-clock hours and, where
    the records hold it (``cpu_time_s``), the CPU hours (every thread), and the median wall minutes a pile."""
    rows = []
    for run in runs:
        per_pile: dict[int, float] = {}
        for r in run.records:
            per_pile[r["pile"]] = per_pile.get(r["pile"], 0.0) + r.get("wall_time_s", 0.0)
        cpu = [r.get("cpu_time_s") for r in run.records]
        rows.append({"configuration": run.label, "piles": len(per_pile), "wall_h": sum(per_pile.values()) / 3600,
                     "cpu_h": None if None in cpu or not cpu else sum(cpu) / 3600,
                     "pile_wall_min": float(np.median(list(per_pile.values()))) / 60 if per_pile else float("nan")})
    return rows


def _cost_lines(runs: list[Run]) -> list[str]:
    rows = cost_rows(runs)
    lines = ["", "**What the runs cost** (the attempts' wall-clock and CPU time, summed, on the machines that ran "
             "them; a pile: the median of its attempts' wall time summed):", "",
             "| Configuration | Piles | Wall (h) | CPU (h) | Wall per pile (min) |", "|---|---:|---:|---:|---:|"]
    for r in rows:
        cpu = "-" if r["cpu_h"] is None else f"{r['cpu_h']:.2f}"
        lines.append(f"| {r['configuration']} | {r['piles']} | {r['wall_h']:.2f} | {cpu} | {r['pile_wall_min']:.1f} |")
    wall, cpus = sum(r["wall_h"] for r in rows), [r["cpu_h"] for r in rows]
    cpu = "-" if None in cpus else f"{sum(cpus):.2f}"
    lines.append(f"| All rows | {sum(r['piles'] for r in rows)} | {wall:.2f} | {cpu} | |")
    return lines


def write_table(runs: list[Run], out_dir: Path) -> tuple[Path, Path]:
    """``table2.md`` and ``table2.csv`` in ``out_dir``."""
    out_dir = Path(out_dir)
    rows = table_rows(runs)
    diagnostics = diagnostic_rows(runs)
    csv_path, md_path = out_dir / "table2.csv", out_dir / "table2.md"
    write_csv(csv_path, (*COLUMNS, *DIAGNOSTIC_COLUMNS), ({**r, **d} for r, d in zip(rows, diagnostics)))
    lines = [
        "| Configuration | Success rate (%) | 95 % CI, piles | 95 % CI, attempts | Mean time per pick (s) | MPPH "
        "| MPPH 95 % CI | Mean viewpoints | Attempts | Piles | Objects cleared (%) | Reaches, nothing executed |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(f"| {r['configuration']} | {r['success_rate_pct']:.1f} | {r['pile_ci95_pct']} | "
                     f"{r['success_ci95_pct']} | {r['mean_time_s']:.2f} | {r['mpph']:.0f} | {r['mpph_ci95']} | "
                     f"{r['mean_viewpoints']:.1f} | {r['attempts']} | {r['piles']} | "
                     f"{_fmt(r['objects_cleared_pct'])} | {r[NO_GRASP]} |")
    lines.append("")
    lines.append("Success-rate intervals: a bootstrap over piles (10,000 resamples, seeded; attempts on one pile "
                 "are not independent) and the Wilson interval over attempts (too narrow for that reason); the "
                 "MPPH interval follows from the Wilson one at the observed mean time. Times are simulated "
                 "seconds from the start of the reach until the gripper closed (Morrison et al. 2019, Sec. VI). "
                 "An attempt is an executed grasp; a reach that executed nothing (`no_grasp`: its map held no "
                 "cell to pick, or, with `experiment.attempt_unexecutable=false`, nothing the hand could execute, "
                 "which ends the pile) is counted in the last column, outside the success rate. "
                 "Objects cleared: delivered to the drop bin, of the objects the piles started with.")
    lines += ["", "**Beside the paper** (Morrison et al. 2019, Table II: a real Panda, 20-object piles, "
              "success per attempt):", "",
              "| Configuration | Success (%) | Paper | Time per pick (s) | Paper | MPPH | Paper | Viewpoints | Paper |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for run, r in zip(runs, rows):
        paper = PAPER_TABLE_II.get(run.key)
        theirs = ["-"] * 4 if paper is None else [f"{paper.success_pct:.0f}", f"{paper.time_s:.1f}",
                                                  f"{paper.mpph:.0f}", f"{paper.viewpoints:.0f}"]
        ours = [f"{r['success_rate_pct']:.1f}", f"{r['mean_time_s']:.2f}", f"{r['mpph']:.0f}",
                f"{r['mean_viewpoints']:.1f}"]
        lines.append(f"| {r['configuration']} | " + " | ".join(f"{o} | {t}" for o, t in zip(ours, theirs)) + " |")
    lines += ["", f"**How the camera moved**: mean viewpoints per attempt, the share of camera positions within "
              f"{100 * (0.15 - EDGE_XY_M):.1f} cm of the workspace's edge (|x| or |y| >= {100 * EDGE_XY_M:.1f} cm) "
              f"and below {100 * LOW_VIEW_Z_M:.0f} cm (the shipped detector's weakest height band on its card), "
              f"and of reach steps descending at the cap (vertical share {CAPPED_DESCENT_SHARE:g}):", "",
              "| Configuration | Viewpoints | Paper | On the edge (%) | Below "
              f"{100 * LOW_VIEW_Z_M:.0f} cm (%) | Capped descent (%) |", "|---|---:|---:|---:|---:|---:|"]
    for run, r in zip(runs, rows):
        paper, moved = PAPER_TABLE_II.get(run.key), reach_statistics(run.records)
        lines.append(f"| {r['configuration']} | {r['mean_viewpoints']:.1f} | "
                     f"{'-' if paper is None else f'{paper.viewpoints:.0f}'} | {_fmt(100 * moved['edge_share'])} | "
                     f"{_fmt(100 * moved['low_share'])} | {_fmt(100 * moved['capped_share'])} |")
    lines += ["", "**Why attempts ended** (% of attempts; collision rates of executed grasps by the distance from "
              f"the grasp centre to the nearest inner wall, {NEAR_WALL_M * 100:.0f} cm apart; valid: the grasp "
              "matches a ground-truth grasp of the pile, judged with `experiment.judge_grasps=true`; executable: the "
              "hand could execute the grasp cleanly, the others tried anyway under the paper's protocol):", "",
              "| Configuration | " + " | ".join(ATTEMPT_REASONS) + " | collisions near a wall | collisions away "
              "from walls | grasps near a wall | aimed at the floor | judged | valid | valid but failed | "
              "... of those executable | not valid but succeeded | executable | success when executable |",
              "|---|" + "---:|" * (len(ATTEMPT_REASONS) + 11)]
    for r, d in zip(rows, diagnostics):
        cells = [_fmt(d[f"{reason}_pct"]) for reason in ATTEMPT_REASONS]
        cells += [_fmt(d[k]) for k in ("collision_near_wall_pct", "collision_far_from_wall_pct", "near_wall_pct",
                                        "aimed_at_floor_pct")]
        cells += [str(d["judged"]), _fmt(d["grasp_valid_pct"]), _fmt(d["valid_but_failed_pct"]),
                  _fmt(d["executable_valid_but_failed_pct"]), _fmt(d["invalid_but_succeeded_pct"]), _fmt(d["executable_pct"]), _fmt(d["executable_success_pct"])]
        lines.append(f"| {r['configuration']} | " + " | ".join(cells) + " |")
    lines += (_fate_lines(runs) + _loss_lines(runs) + _left_lines(runs) + _material_lines(runs)
              + _judge_miss_lines(runs) + _push_lines(runs) + _unseen_lines(runs) + _cost_lines(runs))
    write_csv(out_dir / "fates.csv", FATE_COLUMNS, fate_rows(runs))
    md_path.write_text("\n".join(lines) + "\n")
    return md_path, csv_path


def write_csv(path: Path, columns, rows) -> None:
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)
