"""A rerun against a reference table: rows matched by config, values against pile intervals."""

from pathlib import Path

import pytest

from mvp_tasks.experiment.agreement import agreement_rows, material_agreement_rows, write_agreement
from mvp_tasks.experiment.report import Run
from mvp_tasks.experiment.rows import RowKey


def _run(key, outcomes_per_pile, label=""):
    """A run whose pile p had the attempts ``outcomes_per_pile[p]`` (True: delivered), of 4 objects."""
    records = [{"pile": p, "attempt": a, "success": ok, "sim_time_s": 5.0, "viewpoints": 1, "objects_in_bin": 4,
                "reason": "success" if ok else "missed"}
               for p, outcomes in enumerate(outcomes_per_pile) for a, ok in enumerate(outcomes)]
    piles = [{"pile": p, "objects": 4, "picked": sum(o)} for p, o in enumerate(outcomes_per_pile)]
    return Run(Path("/r"), key, {}, records, piles, label)


def test_a_row_is_checked_against_the_same_rows_intervals():
    mixed = [[True, True, False, True], [True, False, False, True]] * 3
    reference = [_run(RowKey.mvp(0.2), mixed), _run(RowKey.single_view(), [[True] * 4] * 6)]
    rerun = [_run(RowKey.mvp(0.2), mixed[:3], label="renamed"), _run(RowKey.single_view(), [[False] * 4] * 3),
             _run(RowKey.mvp(0.7), mixed)]
    rows = {r["configuration"]: r for r in agreement_rows(rerun, reference)}
    assert set(rows) == {"renamed", "Single viewpoint"}  # MVP 0.7 is not in the reference
    mvp = rows["renamed"]
    assert mvp["piles"] == 3 and mvp["success_pct"] == pytest.approx(100 * 8 / 12)
    assert mvp["success_reference_pct"] == pytest.approx(62.5)
    assert mvp["success_reference_same_piles_pct"] == pytest.approx(100 * 8 / 12)
    assert mvp["success_inside_all"] and mvp["success_inside_same"] and mvp["cleared_inside_same"]
    single = rows["Single viewpoint"]
    assert single["success_pct"] == 0.0 and not single["success_inside_all"] and not single["cleared_inside_same"]


def test_no_common_row_is_an_error(tmp_path):
    with pytest.raises(ValueError, match="has none of the source's rows"):
        write_agreement([_run(RowKey.mvp(0.7), [[True]])], [_run(RowKey.mvp(0.2), [[True]])], "ref", tmp_path)
    path = write_agreement([_run(RowKey.mvp(0.2), [[True]])], [_run(RowKey.mvp(0.2), [[True]])], "ref", tmp_path)
    assert "| MVP, gamma = 0.2 | 1 | 100.0 |" in path.read_text()


def test_the_camera_table_sets_each_row_beside_the_reference_on_the_same_piles():
    from mvp_tasks.experiment.agreement import camera_rows

    def with_paths(run, paths):  # one trajectory per attempt, in order
        for record, path in zip(run.records, paths):
            record["trajectory"], record["viewpoints"] = path, len(path)
        return run

    edge, middle = [[0.0, 0.0, 0.5], [0.149, 0.0, 0.45]], [[0.0, 0.0, 0.5], [0.0, 0.0, 0.45], [0.0, 0.0, 0.4]]
    reference = with_paths(_run(RowKey.mvp(0.2), [[True], [True], [True]]), [edge, edge, middle])
    rerun = with_paths(_run(RowKey.mvp(0.2), [[True], [True]]), [middle, middle])
    (row,) = camera_rows([rerun], [reference])
    assert row["piles"] == 2 and row["paper_viewpoints"] == 36
    assert row["reference_viewpoints"] == 2.0 and row["viewpoints"] == 3.0  # the reference on piles 0-1 only
    assert row["reference_edge_pct"] == 50.0 and row["edge_pct"] == 0.0
    assert row["capped_pct"] == 0.0  # straight down is not the capped share


def test_the_references_objects_are_classed_by_the_reruns_materials(tmp_path):
    before = _run(RowKey.single_view(), [[True, False]])  # recorded before fates and materials
    before.records[0].update(held_object="cup", target_object="cup")
    before.records[1]["target_object"] = "box"
    after = _run(RowKey.single_view(), [[False, True]])
    after.records[0]["target_object"], after.records[1]["target_object"] = "box", "box"
    after.piles[0].update(materials={"cup": "transparent", "box": "matte"},
                          fates={"cup": "in_bin", "box": "delivered"})
    rows = {r["material"]: r for r in material_agreement_rows([after], [before])}
    assert (rows["transparent"]["attempts"], rows["transparent"]["delivered"]) == (0, 0)
    ref = rows["transparent"]["reference"]
    assert (ref["attempts"], ref["successes"], ref["objects"], ref["delivered"]) == (1, 1, 1, 1)
    assert rows["matte"]["reference"]["delivered"] == 0 and rows["matte"]["delivered"] == 1
    text = write_agreement([after], [before], "ref", tmp_path).read_text()
    assert "| Single viewpoint | transparent | 1 | 1 | 0 | 100 | - | - | - | 100 | 0 |" in text
