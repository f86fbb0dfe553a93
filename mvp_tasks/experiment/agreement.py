"""Does a rerun agree with a reference table? Each row of the rerun, matched to the reference's
row by its config (``RowKey``), with its success per grasp and objects cleared beside the
reference row's pile-bootstrap 95 % intervals: over all the reference's piles, and over the
piles the rerun ran. A rerun on another kind of CPU, or at another precision, runs other piles
in effect (a pile diverges at the first grasp any rounding moves), so agreement means falling
inside those intervals, not equality. And how the camera moved in each row, beside the
reference's on the same piles and the paper's viewpoints; and, where the rerun's piles record
their objects' materials, each material's attempts and deliveries in both, the reference's
objects classed by the rerun's materials (the same piles hold the same objects, whatever they
look like).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from mvp_tasks.experiment.metrics import reach_statistics, summarize
from mvp_tasks.experiment.paper import PAPER_TABLE_II
from mvp_tasks.experiment.report import Run, material_rows, share_pct
from mvp_tasks.experiment.statistics import (
    Estimate,
    cleared_counts,
    paired_ratio_difference,
    pile_counts,
    pooled_ratio,
)


def _on_piles(counts: dict[int, tuple[int, int]], piles: set[int]) -> dict[int, tuple[int, int]]:
    return {p: c for p, c in counts.items() if p in piles}


def _pct(estimate: Estimate) -> str:
    return "-" if estimate.piles == 0 else f"{100 * estimate.low:.0f}-{100 * estimate.high:.0f}"


def _signed(estimate: Estimate) -> str:
    return "-" if estimate.piles == 0 else f"{100 * estimate.low:+.0f} to {100 * estimate.high:+.0f}"


def _inside(value: float, estimate: Estimate) -> bool:
    return estimate.piles > 0 and estimate.low <= value <= estimate.high


def _matched(runs: list[Run], reference: list[Run]):
    """(run, the reference's run of the same row, the piles the run finished) for each run the
    reference also has."""
    by_key = {run.key: run for run in reference}
    for run in runs:
        if run.key in by_key:
            yield run, by_key[run.key], {int(p["pile"]) for p in run.piles}


def agreement_rows(runs: list[Run], reference: list[Run]) -> list[dict]:
    """One row per run that the reference also has: its figures and the reference's intervals."""
    rows = []
    for run, ref, piles in _matched(runs, reference):
        row = {"configuration": run.label, "piles": len(piles)}
        for name, counts, ref_counts in (
                ("success", pile_counts(run.records), pile_counts(ref.records)),
                ("cleared", cleared_counts(run.records, run.piles), cleared_counts(ref.records, ref.piles))):
            value = pooled_ratio(_on_piles(counts, piles)).value
            everywhere, same = pooled_ratio(ref_counts), pooled_ratio(_on_piles(ref_counts, piles))
            diff = paired_ratio_difference(_on_piles(counts, piles), _on_piles(ref_counts, piles))
            row.update({f"{name}_pct": 100 * value, f"{name}_reference_pct": 100 * everywhere.value,
                        f"{name}_reference_ci95": _pct(everywhere),
                        f"{name}_reference_same_piles_pct": 100 * same.value,
                        f"{name}_reference_same_piles_ci95": _pct(same),
                        f"{name}_inside_all": _inside(value, everywhere), f"{name}_inside_same": _inside(value, same),
                        f"{name}_difference_pct": 100 * diff.value, f"{name}_difference_ci95": _signed(diff)})
        rows.append(row)
    return rows


def camera_rows(runs: list[Run], reference: list[Run]) -> list[dict]:
    """One row per run that the reference also has: mean viewpoints and the shares of camera
    positions on the workspace's edge and of steps descending at the cap (``metrics.reach_statistics``),
    the reference's on the piles the run ran beside them, and the paper's viewpoints."""
    rows = []
    for run, ref, piles in _matched(runs, reference):
        before = [r for r in ref.records if int(r["pile"]) in piles]
        paper = PAPER_TABLE_II.get(run.key)
        row = {"configuration": run.label, "piles": len(piles),
               "paper_viewpoints": float("nan") if paper is None else paper.viewpoints}
        for prefix, records in (("reference_", before), ("", run.records)):
            moved = reach_statistics(records)
            row.update({f"{prefix}viewpoints": summarize(records)["mean_viewpoints"],
                        f"{prefix}edge_pct": 100 * moved["edge_share"], f"{prefix}capped_pct": 100 * moved["capped_share"]})
        rows.append(row)
    return rows


def _camera_lines(runs: list[Run], reference: list[Run]) -> list[str]:
    lines = ["", "## How the camera moved", "",
             "Mean viewpoints per executed attempt, the share of camera positions on the workspace's edge and of "
             "reach steps descending at the cap (`metrics.reach_statistics`): the reference's on the same piles, "
             "then this run's; the paper's viewpoints (Table II).", "",
             "| Configuration | Piles | Viewpoints, paper | Viewpoints, reference | Viewpoints | On the edge, reference (%) "
             "| On the edge (%) | Capped descent, reference (%) | Capped descent (%) |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in camera_rows(runs, reference):
        paper = "-" if r["paper_viewpoints"] != r["paper_viewpoints"] else f"{r['paper_viewpoints']:.0f}"
        lines.append(f"| {r['configuration']} | {r['piles']} | {paper} | {r['reference_viewpoints']:.1f} | "
                     f"{r['viewpoints']:.1f} | {r['reference_edge_pct']:.1f} | {r['edge_pct']:.1f} | "
                     f"{r['reference_capped_pct']:.0f} | {r['capped_pct']:.0f} |")
    return lines


def material_agreement_rows(runs: list[Run], reference: list[Run]) -> list[dict]:
    """Per run whose piles record materials and that the reference also has, and per material:
    ``report.material_rows`` of the run and of the reference on the same piles, the reference's
    objects classed by the run's materials (its deliveries from its fates, or, for piles recorded
    before them, from the objects its successes held)."""
    rows = []
    for run, ref, _ in _matched(runs, reference):
        materials = {p["pile"]: p["materials"] for p in run.piles if "materials" in p}
        if len(materials) < len(run.piles):
            continue
        ref_piles = []
        for p in ref.piles:
            if p["pile"] not in materials:
                continue
            fates = p.get("fates")
            if fates is None:
                held = {r.get("held_object") for r in ref.records if r["pile"] == p["pile"] and r["success"]}
                fates = {name: "delivered" if name in held else "not delivered" for name in materials[p["pile"]]}
            ref_piles.append({**p, "materials": materials[p["pile"]], "fates": fates})
        ref_run = replace(ref, records=[r for r in ref.records if r["pile"] in materials], piles=ref_piles)
        before = {r["material"]: r for r in material_rows([ref_run])}
        for row in material_rows([run]):
            rows.append({**row, "reference": before.get(row["material"])})
    return rows


def _material_lines(runs: list[Run], reference: list[Run]) -> list[str]:
    rows = material_agreement_rows(runs, reference)
    if not rows:
        return []
    lines = ["", "## By material", "",
             "Per material, the attempts aimed at its objects (by the object under the grasp's centre), their success "
             "and the share of the judged ones that match a ground-truth grasp, and its objects delivered: the "
             "reference's on the same piles, its objects classed by this run's materials, then this run's.", "",
             "| Configuration | Material | Objects | Attempts, reference | Attempts | Success, reference (%) | Success (%) "
             "| Valid, reference (%) | Valid (%) | Delivered, reference (%) | Delivered (%) |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        b = r["reference"] or {"attempts": 0, "successes": 0, "judged": 0, "valid": 0, "objects": 0, "delivered": 0}
        lines.append(f"| {r['configuration']} | {r['material']} | {r['objects']} | {b['attempts']} | {r['attempts']} | "
                     f"{share_pct(b['successes'], b['attempts'])} | {share_pct(r['successes'], r['attempts'])} | "
                     f"{share_pct(b['valid'], b['judged'])} | {share_pct(r['valid'], r['judged'])} | "
                     f"{share_pct(b['delivered'], b['objects'])} | {share_pct(r['delivered'], r['objects'])} |")
    return lines


def write_agreement(runs: list[Run], reference: list[Run], reference_name: str, out_dir: Path) -> Path:
    """``agreement.md`` in ``out_dir``; raises ValueError when no row is in both."""
    rows = agreement_rows(runs, reference)
    if not rows:
        raise ValueError(f"reference={reference_name!r} has none of the source's rows")
    lines = [f"# Against {reference_name}", "",
             "Success per grasp and objects cleared (%) of each row, beside the reference row's value and "
             "pile-bootstrap 95 % interval, over all its piles and over the piles run here, whether it lies within each, "
             "and the difference from the reference on the same piles with its paired bootstrap 95 % interval.",
             "",
             "| Configuration | Piles | Success | Reference (all piles) | Reference (same piles) | Within (all / same) | "
             "Difference | Cleared | Reference (all piles) | Reference (same piles) | Within (all / same) | Difference |",
             "|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---|---:|"]
    for r in rows:
        cells = [r["configuration"], str(r["piles"])]
        for name in ("success", "cleared"):
            cells += [f"{r[f'{name}_pct']:.1f}",
                      f"{r[f'{name}_reference_pct']:.1f} ({r[f'{name}_reference_ci95']})",
                      f"{r[f'{name}_reference_same_piles_pct']:.1f} ({r[f'{name}_reference_same_piles_ci95']})",
                      "/".join("yes" if r[f"{name}_inside_{k}"] else "**no**" for k in ("all", "same")),
                      f"{r[f'{name}_difference_pct']:+.1f} ({r[f'{name}_difference_ci95']})"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += _camera_lines(runs, reference) + _material_lines(runs, reference)
    path = Path(out_dir) / "agreement.md"
    path.write_text("\n".join(lines) + "\n")
    return path
