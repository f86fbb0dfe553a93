"""Merging the shards of a Table II row, and refusing runs that are not shards of one row."""

from pathlib import Path

import numpy as np
import pytest

from mvp_tasks.experiment.report import Run, merge_shards
from mvp_tasks.experiment.rows import GRID_MAP, RowKey


def _run(path, piles, key=None, label=""):
    records = [{"pile": p, "attempt": a, "success": a == 0, "sim_time_s": 3.0 + a, "viewpoints": 1,
                "objects_in_bin": 2 - a, "reason": "success" if a == 0 else "missed"} for p in piles for a in (0, 1)]
    return Run(Path(path), key or RowKey.single_view(), {"_target_": "SingleViewPolicy"}, records,
               [{"pile": p, "objects": 2, "picked": 1, "objects_left": 1} for p in piles], label)


def _config(start, piles, **extra):
    return {"experiment": {"seed": 0, "pile_start": start, "piles": piles, **extra}, "output_dir": f"/o/{start}",
            "controller": {"_target_": "SingleViewPolicy"}}


def test_shards_merge_pile_by_pile():
    runs = [_run("/o/2", [2, 3]), _run("/o/0", [0, 1])]
    (merged,) = merge_shards(runs, [_config(2, 2), _config(0, 2)])
    assert [r["pile"] for r in merged.records] == [0, 0, 1, 1, 2, 2, 3, 3]
    assert [p["pile"] for p in merged.piles] == [0, 1, 2, 3]
    assert merged.summary["attempts"] == 8 and merged.summary["piles"] == 4


def test_shards_that_disagree_beyond_the_pile_range_are_refused():
    runs = [_run("/o/0", [0]), _run("/o/1", [1])]
    with pytest.raises(ValueError, match=r"differ in \['experiment.seed'\]"):
        merge_shards(runs, [_config(0, 1), {**_config(1, 1), "experiment": {"seed": 1, "pile_start": 1, "piles": 1}}])


def test_a_pile_in_two_shards_is_refused():
    runs = [_run("/o/0", [0, 1]), _run("/o/1", [1, 2])]
    with pytest.raises(ValueError, match="pile 1 is in both"):
        merge_shards(runs, [_config(0, 2), _config(1, 2)])


def test_rows_with_their_own_keys_are_left_alone():
    runs = [_run("/o/a", [0]), _run("/o/b", [0], RowKey.no_exploration())]
    merged = merge_shards(runs, [_config(0, 1), _config(0, 1, max_attempts=3)])
    assert [r.label for r in merged] == ["Single viewpoint", "No exploration"]


def test_stress_summary():
    from mvp_tasks.experiment.stress import one_line, summarize_stress

    base = {"objects": 20, "respawned": 0, "nan": False, "exploded": False, "max_speed_mps": 0.01,
            "max_penetration_m": 0.001}
    records = [{**base, "settle_s": s, "escaped": e} for s, e in ((1.0, 0), (2.0, 1), (3.0, 0))]
    records[2].update(nan=True, max_speed_mps=float("nan"), max_penetration_m=0.004)
    s = summarize_stress(records, wall_s=12.0)
    assert (s["piles"], s["objects"], s["escaped_objects"], s["piles_with_escapes"], s["nan_piles"]) == (3, 60, 1, 1, 1)
    assert s["settle_s_median"] == 2.0 and s["settle_s_p99"] == pytest.approx(2.98)
    assert s["max_penetration_m"] == 0.004 and s["max_speed_mps"] == 0.01
    assert one_line(s).startswith("3 piles, 60 objects: 1 escaped (1 piles")


def test_comparisons_pair_mvp_with_the_baselines(tmp_path):
    from mvp_tasks.experiment.comparisons import write_comparisons

    single = _run("/o/sv", [0, 1, 2])
    mvp = _run("/o/mvp", [0, 1, 2], RowKey.mvp(0))
    for r in mvp.records:
        r.update(success=True, reason="success", viewpoints=31, sim_time_s=r["sim_time_s"] + 2)
    for p in mvp.piles:  # its piles started with 4 objects: 2 of 4 cleared, as single view's 1 of 2
        p["objects"] = 4
    path = write_comparisons([single, mvp], tmp_path)
    text = path.read_text()
    assert "| MVP, gamma = 0 | Single viewpoint | 3 | +50.0 | +50.0 to +50.0 | 3 | +0.0 | +0.0 to +0.0 |" in text
    # 30 more views and 2 s more a pick; MPPH 3600 x 6 / 33 s against 3600 x 3 / 21 s
    assert "| MVP, gamma = 0 | Single viewpoint | 3 | +30.0 | +30.0 to +30.0 | +2.00 | +2.00 to +2.00 | +140 |" in text
    assert (tmp_path / "comparisons.csv").read_text().count("\n") == 2
    per_pile = (tmp_path / "per_pile.csv").read_text().splitlines()
    assert per_pile[0] == "configuration,pile,success_rate_pct" and len(per_pile) == 7
    assert (tmp_path / "time_vs_objects.csv").exists()


def test_objects_cleared_counts_deliveries_of_finished_piles():
    from mvp_tasks.experiment.report import objects_cleared_pct

    run = _run("/o/sv", [0, 1])  # one success per pile, 2 objects each
    assert objects_cleared_pct(run) == 50.0
    run.piles[1]["picked"] = 0  # the drop bin's own count does not matter
    assert objects_cleared_pct(run) == 50.0
    run.piles.pop()  # a pile not finished is left out
    assert objects_cleared_pct(run) == 50.0


def test_row_labels_tell_the_single_view_baseline_from_its_grid_map_ablation():
    single = {"_target_": "mvp_tasks.planning.baselines.SingleViewPolicy"}
    paper = RowKey.of({"controller": single, "map": {"_target_": "mvp_tasks.mapping.single_frame.SingleFrameGrasps"}})
    ablation = RowKey.of({"controller": single, "map": {"_target_": "mvp_tasks.mapping.grid_map.GridMap"}})
    assert (paper.variant, ablation.variant) == (None, GRID_MAP)
    assert paper.label == "Single viewpoint" and ablation.label == "Single viewpoint, grid map"
    no_exploration = RowKey.of({"controller": {"_target_": "mvp_tasks.planning.baselines.NoExplorationPolicy"}})
    assert paper.sort_key < ablation.sort_key < no_exploration.sort_key
    assert RowKey.of({"controller": {"_target_": "mvp_tasks.planning.mvp.MVPPolicy", "gamma": 0.2}}).label == \
        "MVP, gamma = 0.2"


_GGCNN = {"_target_": "mvp_tasks.perception.ggcnn.GGCNNPredictor"}
_ORACLE = {"_target_": "mvp_tasks.perception.oracle.OracleGraspPredictor"}
_MVP = {"_target_": "mvp_tasks.planning.mvp.MVPPolicy"}
_FIXED = {"_target_": "mvp_tasks.planning.baselines.FixedSpiralPolicy"}
_GRID = {"_target_": "mvp_tasks.mapping.grid_map.GridMap"}


@pytest.mark.parametrize("config, key, label, sort_key", [
    ({"controller": {**_MVP, "gamma": 0}, "map": _GRID, "perception": _GGCNN}, RowKey.mvp(0.0),
     "MVP, gamma = 0", (3, 0.0)),
    ({"controller": {**_MVP, "gamma": 0.2}, "perception": _ORACLE}, RowKey.mvp(0.2, "oracle"),
     "MVP, gamma = 0.2, oracle perception", (-1, 3, 0.2)),
    ({"controller": {**_FIXED, "n_views": 50}, "perception": _GGCNN}, RowKey.fixed(50),
     "Fixed data collection, 50 views", (2, 50)),
    ({"controller": {"_target_": "x.SingleViewPolicy"}, "map": _GRID, "perception": _ORACLE},
     RowKey.single_view("oracle", GRID_MAP), "Single viewpoint, grid map, oracle perception", (-1, 0, 1)),
    ({"controller": {"_target_": "x.NoExplorationPolicy"}, "perception": _GGCNN}, RowKey.no_exploration(),
     "No exploration", (1, 0)),
    ({"controller": {"_target_": "x.RandomPolicy"}, "perception": {"_target_": "x.NoisyPredictor"}},
     RowKey("RandomPolicy", perception="NoisyPredictor"), "RandomPolicy", (9, 0)),
    ({}, RowKey("?", perception=""), "?", (9, 0)),
])
def test_a_row_key_comes_from_the_config_and_names_its_label_and_place(config, key, label, sort_key):
    assert RowKey.of(config) == key and hash(RowKey.of(config)) == hash(key)
    assert (key.label, key.sort_key) == (label, sort_key)


def test_an_mvp_run_without_gamma_is_one_row():
    config = {"controller": _MVP, "perception": _GGCNN}
    assert RowKey.of(config) == RowKey.of(config) and RowKey.of(config).gamma is None
    assert RowKey.of(config).label == "MVP, gamma = nan"


def test_rows_are_found_by_their_config_not_their_label(tmp_path):
    from mvp_tasks.experiment.archive import RunFiles
    from mvp_tasks.experiment.comparisons import write_comparisons
    from mvp_tasks.experiment.report import rows_of

    def files(name, controller, perception=_GGCNN):
        run = _run(f"/o/{name}", [0, 1])
        config = {**_config(0, 2), "controller": controller, "perception": perception}
        return RunFiles(Path(f"/o/{name}"), config, run.records, run.piles)

    # the same label, "MVP, gamma = 0.2", but other configs: two rows, not shards of one
    near = files("near", {**_MVP, "gamma": 0.2000001})
    noisy = files("noisy", {**_MVP, "gamma": 0.2}, {"_target_": "x.NoisyPredictor"})
    runs = rows_of([files("mvp", {**_MVP, "gamma": 0.2}), near, noisy,
                    files("single", {"_target_": "x.SingleViewPolicy"})])
    assert [r.label for r in runs] == ["Single viewpoint", *["MVP, gamma = 0.2"] * 3]
    assert [r.key for r in runs[1:]] == [RowKey.mvp(0.2), RowKey("MVPPolicy", 0.2, perception="NoisyPredictor"),
                                         RowKey.mvp(0.2000001)]  # sorted by gamma, stable
    # only the ggcnn gamma = 0.2 row is compared, and under whatever label it is shown
    for run in runs:
        run.label = {RowKey.mvp(0.2): "MVP (gamma 0.2)", RowKey.single_view(): "SV"}.get(run.key, "other")
    write_comparisons(runs, tmp_path)
    _, row = (tmp_path / "comparisons.csv").read_text().splitlines()
    assert row.startswith("MVP (gamma 0.2),SV,2,")


def _write_run(folder: Path, run: Run, config: dict) -> None:
    import json

    folder.mkdir(parents=True)
    (folder / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in run.records))
    (folder / "piles.jsonl").write_text("".join(json.dumps(p) + "\n" for p in run.piles))
    (folder / "summary.json").write_text(json.dumps({"config": config}))


def test_an_archive_gives_back_the_rows_of_its_multirun_folder(tmp_path):
    import gzip
    import json

    from mvp_tasks.experiment.archive import read_archive, write_archive
    from mvp_tasks.experiment.report import find_runs

    mvp = {"_target_": "mvp_tasks.planning.mvp.MVPPolicy", "gamma": 0.2}
    _write_run(tmp_path / "m" / "0", _run("/o/0", [0, 1]), _config(0, 2))
    _write_run(tmp_path / "m" / "1", _run("/o/2", [2]), _config(2, 1))
    _write_run(tmp_path / "m" / "2", _run("/o/9", [0]), {**_config(0, 1), "controller": mvp})
    (tmp_path / "m" / "3").mkdir()  # a run that never attempted: not a row
    (tmp_path / "m" / "3" / "results.jsonl").write_text("")
    archive = write_archive(tmp_path / "m", tmp_path / "records.jsonl.gz", lambda c: RowKey.of(c).label)
    assert archive.read_bytes() == write_archive(tmp_path / "m", tmp_path / "again.gz",
                                                 lambda c: RowKey.of(c).label).read_bytes()
    lines = [json.loads(line) for line in gzip.open(archive, "rt")]
    assert [line["record"] for line in lines].count("attempt") == 8
    assert {line["row"] for line in lines} == {"Single viewpoint", "MVP, gamma = 0.2"}
    assert [run.path.name for run in read_archive(archive)] == ["0", "1", "2"]
    from_folder, from_archive = find_runs(tmp_path / "m"), find_runs(archive)
    assert [r.label for r in from_archive] == [r.label for r in from_folder] == ["Single viewpoint",
                                                                                "MVP, gamma = 0.2"]
    for a, b in zip(from_folder, from_archive):
        assert (a.records, a.piles, a.summary) == (b.records, b.piles, b.summary)


def test_a_damaged_archive_names_its_line(tmp_path):
    import gzip

    from mvp_tasks.experiment.archive import read_archive

    path = tmp_path / "records.jsonl.gz"
    with gzip.open(path, "wt") as f:
        f.write('{"record": "attempt", "run": "0", "pile": 0}\n')
    with pytest.raises(ValueError, match="line 1: record 'attempt' of run '0'"):
        read_archive(path)


def test_table2_puts_the_papers_figures_beside_each_row(tmp_path):
    from mvp_tasks.experiment.paper import PAPER_TABLE_II
    from mvp_tasks.experiment.report import write_table

    runs = [_run("/o/mvp", [0, 1], key=RowKey.mvp(0.2)), _run("/o/sv", [0, 1], key=RowKey.single_view(variant=GRID_MAP))]
    md, _ = write_table(runs, tmp_path)
    text = md.read_text()
    assert "| MVP, gamma = 0.2 | 50.0 | 79 | 3.50 | 9.2 |" in text and "| 308 |" in text
    assert "| Single viewpoint, grid map | 50.0 | - |" in text  # this project's row: none in the paper
    assert len(PAPER_TABLE_II) == 13 and PAPER_TABLE_II[RowKey.single_view()].mpph == 281


def test_objects_cleared_counts_what_the_drop_bin_holds_once_piles_record_fates():
    from mvp_tasks.experiment.report import fate_rows, objects_cleared_pct
    from mvp_tasks.fates import PILE_FATES

    run = _run("/o/sv", [0])  # one successful attempt of two
    assert objects_cleared_pct(run) == 50.0
    (old,) = fate_rows([run])
    assert (old["delivered"], old["in_bin"], old["out_of_both"], old["floor"]) == (1, 1, 0, None)
    counts = dict.fromkeys(PILE_FATES, 0) | {"delivered": 2}  # that attempt delivered both objects
    run.piles[0].update(fate_counts=counts, objects_left=0)
    assert objects_cleared_pct(run) == 100.0
    (row,) = fate_rows([run])
    assert (row["successes"], row["delivered"], row["out_of_both"], row["floor"]) == (1, 2, 0, 0)
    run.piles[0]["fate_counts"] = counts | {"delivered": 1, "floor": 1}  # one knocked out
    (row,) = fate_rows([run])
    assert (row["delivered"], row["out_of_both"], row["floor"]) == (1, 1, 1)
    run.piles[0].update(fate_counts=counts | {"delivered": 1, "on_robot": 1}, objects_left=1)  # over the bin
    (row,) = fate_rows([run])
    assert (row["in_bin"], row["out_of_both"], row["on_robot"]) == (0, 1, 1)


def test_what_is_left_is_counted_by_how_it_lies_and_by_kind(tmp_path):
    from mvp_tasks.experiment.report import left_rows, write_table

    old, new = _run("/o/old", [0], key=RowKey.mvp(0.2)), _run("/o/sv", [0, 1])
    new.piles[0]["left"] = {"a": {"kind": "ring", "lies": "wall", "covered": False},
                            "b": {"kind": "bowl", "lies": "free", "covered": True}}
    new.piles[1]["left"] = {"c": {"kind": "ring", "lies": "corner", "covered": False}}
    (row,) = left_rows([old, new])  # the row recorded before leftovers were is left out
    assert (row["left"], row["wall"], row["corner"], row["free"], row["covered"]) == (3, 1, 1, 1, 1)
    assert row["kinds"] == {"ring": 2, "bowl": 1}
    md, _ = write_table([old, new], tmp_path)
    assert "| Single viewpoint | 3 | 1 | 1 | 0 | 0 | 0 | 1 | 1 | ring 2, bowl 1 |" in md.read_text()
    new.piles[1]["fates"] = {"c": "on_robot"}  # counted over the bin, but hanging on the fingers
    assert left_rows([new])[0]["left"] == 2


def test_attempts_and_deliveries_are_counted_by_material(tmp_path):
    from mvp_tasks.experiment.report import material_rows, write_table

    run = _run("/o/sv", [0])  # attempt 0 succeeds, attempt 1 misses
    run.records[0]["target_object"], run.records[1]["target_object"] = "cup", "box"
    run.records[0]["grasp_valid"] = True
    run.piles[0].update(materials={"cup": "transparent", "box": "matte"},
                        fates={"cup": "delivered", "box": "in_bin"})
    rows = {r["material"]: r for r in material_rows([run])}
    assert set(rows) == {"matte", "transparent"}
    assert (rows["transparent"]["attempts"], rows["transparent"]["successes"], rows["transparent"]["delivered"]) == (
        1, 1, 1)
    assert (rows["matte"]["attempts"], rows["matte"]["successes"], rows["matte"]["objects"]) == (1, 0, 1)
    md, _ = write_table([run], tmp_path)
    assert rows["transparent"]["valid"] == rows["transparent"]["judged"] == 1 and rows["matte"]["judged"] == 0
    assert "| Single viewpoint | transparent | 1 | 100 | 100 | 1 | 100 |" in md.read_text()
    assert "| Single viewpoint | matte | 1 | 0 | - | 1 | 0 |" in md.read_text()


def test_pushes_are_reported_with_the_attempts_after_them_and_are_not_attempts(tmp_path):
    from mvp_tasks.experiment.report import push_rows, write_table

    run = _run("/o/push", [0], key=RowKey.single_view(recovery="push"), label="Single viewpoint + push")
    push = {"status": "done", "why": "wall", "target_moved_m": 0.05, "time_s": 4.0}
    run.records.insert(0, {**run.records[0], "attempt": 0, "success": False, "reason": "pushed", "push": push})
    for attempt, r in enumerate(run.records):
        r["attempt"] = attempt
    assert run.summary["attempts"] == 2 and run.summary["pushes"] == 1 and run.summary["success_rate"] == 0.5
    (row,) = push_rows([run, _run("/o/sv", [0])])  # a row without pushes has no line
    assert (row["pushes"], row["push_done"], row["push_wall"], row["attempts_after"], row["successes_after"]) == (
        1, 1, 1, 1, 1)
    assert row["target_moved_cm"] == pytest.approx(5.0) and row["push_time_s"] == 4.0
    md, _ = write_table([run], tmp_path)
    assert "| Single viewpoint + push | 1 | 1 | 0 | 0 | 0 | 1 | 0 | 0 | 0 | 5.0 | 4.0 | 1 | 100 |" in md.read_text()


def test_a_row_beyond_the_paper_is_compared_with_its_row_without_the_push():
    from mvp_tasks.experiment.comparisons import comparison_rows

    pushed = _run("/o/push", [0, 1], key=RowKey.single_view(recovery="push"), label="Single viewpoint + push")
    pushed.records[1]["success"] = True  # pile 0: 2 of 2 against 1 of 2
    plain = _run("/o/sv", [0, 1], label="Single viewpoint")
    (row,) = comparison_rows([plain, pushed])
    assert (row["row"], row["against"], row["piles"]) == ("Single viewpoint + push", "Single viewpoint", 2)
    assert row["difference_pct"] == pytest.approx(25.0)


def test_the_oracle_rows_are_compared_with_each_other():
    from mvp_tasks.experiment.comparisons import comparison_rows
    from mvp_tasks.experiment.rows import GRID_MAP

    mvp = _run("/o/omvp", [0, 1], key=RowKey.mvp(0.2, perception="oracle"), label="MVP oracle")
    mvp.records[1]["success"] = True
    single = _run("/o/osv", [0, 1], key=RowKey.single_view(perception="oracle", variant=GRID_MAP), label="SV oracle")
    plain = _run("/o/sv", [0, 1], label="Single viewpoint")  # not the oracle's baseline
    (row,) = comparison_rows([plain, single, mvp])
    assert (row["row"], row["against"], row["piles"]) == ("MVP oracle", "SV oracle", 2)
    assert row["difference_pct"] == pytest.approx(25.0)


def test_objects_out_of_both_bins_are_counted_by_how_they_left_them(tmp_path):
    from mvp_tasks.experiment.report import loss_rows, write_table

    old, new = _run("/o/old", [0], key=RowKey.mvp(0.2)), _run("/o/sv", [0])
    new.piles[0]["fates"] = {"a": "delivered", "b": "floor"}
    new.records[0].update(held_object="a", phase="release", moved={"a": ["in_bin", "delivered"]})
    new.records[1].update(held_object=None, phase="close", moved={"b": ["in_bin", "floor"]})
    (row,) = loss_rows([old, new])  # the row recorded before moves were is left out
    assert (row["out_of_both"], row["knocked"], row["carried"], row["via_robot"]) == (1, 1, 0, 0)
    md, _ = write_table([old, new], tmp_path)
    assert "| Single viewpoint | 1 | 0 | 0 | 0 | 0 | 0 | 1 | 0 | 0 |" in md.read_text()


def test_what_the_runs_cost_sums_the_attempts_wall_and_cpu_time(tmp_path):
    from mvp_tasks.experiment.report import cost_rows, write_table

    run = _run("/o/sv", [0, 1])
    for r, (wall, cpu) in zip(run.records, [(600, 590), (300, 290), (1200, 1190), (1200, 1190)]):
        r.update(wall_time_s=wall, cpu_time_s=cpu)
    (row,) = cost_rows([run])
    assert row["piles"] == 2 and row["pile_wall_min"] == 27.5  # piles of 900 s and 2,400 s
    assert (row["wall_h"], row["cpu_h"]) == pytest.approx((3300 / 3600, 3260 / 3600))
    del run.records[0]["cpu_time_s"]  # recorded before CPU time was: wall time only
    assert cost_rows([run])[0]["cpu_h"] is None
    md, _ = write_table([run], tmp_path)
    assert "| Single viewpoint | 2 | 0.92 | - | 27.5 |" in md.read_text()


def test_success_and_mpph_against_gamma_pair_each_mvp_row_with_gamma_zero(tmp_path):
    from mvp_tasks.experiment.comparisons import gamma_rows, write_comparisons

    runs = {g: _run(f"/o/{g}", [0, 1, 2, 3], RowKey.mvp(g)) for g in (0.0, 0.2, 0.7)}
    for r in runs[0.0].records:  # gamma = 0 succeeds every time; 0.7 once a pile, twice as fast
        r.update(success=True, reason="success")
    for r in runs[0.7].records:
        r["sim_time_s"] /= 2
    extra = _run("/o/push", [0], RowKey.mvp(0.2, recovery="push"))  # beyond the paper: not a gamma row
    rows, slopes = gamma_rows([*runs.values(), extra])
    assert [g["gamma"] for g in rows] == [0.0, 0.2, 0.7] and rows[0]["success_difference_pct"] == 0.0
    assert rows[2]["success_difference_pct"] == -50.0 and rows[2]["piles"] == 4
    assert rows[2]["mpph_difference"] == pytest.approx(3600 * 4 / 14 - 3600 * 8 / 28)
    assert slopes["success_per_gamma"].value == pytest.approx(np.polyfit([0, 0.2, 0.7], [1, 0.5, 0.5], 1)[0])
    assert slopes["success_per_gamma"].piles == 4
    write_comparisons([*runs.values(), extra], tmp_path)
    text = (tmp_path / "comparisons.md").read_text()
    assert "| 0.7 | 4 | -50.0 | -50.0 to -50.0 | +0 |" in text and "over the 4 piles every MVP row ran" in text
    assert (tmp_path / "gamma.csv").read_text().count("\n") == 4
    assert gamma_rows([runs[0.2], runs[0.7]]) == ([], {})  # no gamma = 0 to pair with


def test_what_reproduces_sets_the_papers_findings_beside_ours(tmp_path):
    from mvp_tasks.experiment.comparisons import write_findings

    single, mvp = _run("/o/sv", [0, 1, 2]), _run("/o/mvp", [0, 1, 2], RowKey.mvp(0.2))
    for r in mvp.records:
        r.update(success=True, reason="success")
    text = write_findings([single, mvp], tmp_path).read_text()
    assert ("| MVP (gamma = 0.2) succeeds more often than single view | +11.0 points | +50.0 | +50.0 to +50.0 | 3 | "
            "held |") in text
    assert (tmp_path / "reproduces.csv").read_text().startswith("claim,unit,paper,ours")
    (tmp_path / "alone").mkdir()
    assert "none of the rows" in write_findings([single], tmp_path / "alone").read_text()


def test_fig6_counts_picks_only_and_is_relative_to_one_object():
    from mvp_tasks.experiment.figures import relative_time_curve, time_by_objects

    records = [{"objects_in_bin": 2, "sim_time_s": 9.0, "reason": "success"},
               {"objects_in_bin": 2, "sim_time_s": 11.0, "reason": "missed"},
               {"objects_in_bin": 1, "sim_time_s": 0.0, "reason": "no_grasp"},  # nothing executed: not a pick
               {"objects_in_bin": 1, "sim_time_s": 5.0, "reason": "success"}]
    assert {k: list(v) for k, v in time_by_objects(records).items()} == {1: [5.0], 2: [9.0, 11.0]}
    counts, mean, std = relative_time_curve(records)
    assert list(counts) == [1, 2] and mean == pytest.approx([1.0, 2.0]) and std == pytest.approx([0.0, 0.2])
    assert relative_time_curve(records[:3]) is None  # no pick from a bin of one object


def test_the_papers_mvp_rows_are_mvp_with_the_detector_and_no_push():
    assert RowKey.mvp(0.0).is_paper_mvp and RowKey.mvp(0.7).is_paper_mvp
    assert not RowKey.mvp(0.2, perception="oracle").is_paper_mvp
    assert not RowKey.mvp(0.2, recovery="push").is_paper_mvp
    assert not RowKey.mvp(0.2, missing_depth=True).is_paper_mvp
    assert not RowKey.single_view().is_paper_mvp and not RowKey("MVPPolicy").is_paper_mvp


def test_grasping_where_the_depth_goes_missing_is_a_row_of_its_own_beyond_the_paper():
    config = {"controller": {"_target_": "mvp_tasks.planning.mvp.MVPPolicy", "gamma": 0.2},
              "perception": {"_target_": "mvp_tasks.perception.ggcnn.GGCNNPredictor"},
              "experiment": {"recovery": "push", "grasp_missing_depth": True}}
    key = RowKey.of(config)
    assert key == RowKey.mvp(0.2, recovery="push", missing_depth=True) != RowKey.mvp(0.2, recovery="push")
    assert key.label == "MVP, gamma = 0.2 + push + missing depth"
    assert RowKey.single_view(missing_depth=True).label == "Single viewpoint + missing depth"
    assert RowKey.mvp(0.7).sort_key < RowKey.single_view(missing_depth=True).sort_key  # after the paper's rows


def test_invalid_grasps_are_counted_by_why_they_matched_no_ground_truth_grasp(tmp_path):
    from mvp_tasks.experiment.report import judge_miss_rows, write_table

    run = _run("/o/sv", [0, 1])  # attempt 0 of each pile succeeds, attempt 1 misses
    for r, valid, why in zip(run.records, (False, False, True, False), ("object_unlabelled", "offset", None, "offset")):
        r.update(grasp_valid=valid, unmatched_because=why)
    (row,) = judge_miss_rows([run])
    assert (row["invalid"], row["succeeded"]) == (3, 1)
    assert (row["object_unlabelled"], row["object_unlabelled_succeeded"], row["offset"], row["offset_succeeded"]) == (
        1, 1, 2, 0)
    assert row["angle"] == row["opening"] == row["no_object"] == 0
    md, _ = write_table([run], tmp_path)
    assert "| Single viewpoint | 3 | 1 | 0 of 0 | 1 of 1 | 0 of 2 | 0 of 0 | 0 of 0 |" in md.read_text()
    del run.records[1]["unmatched_because"]  # records judged before the field: no table
    assert judge_miss_rows([run]) == []


def test_grasps_where_the_depth_went_missing_are_counted_by_what_lay_under_them(tmp_path):
    from mvp_tasks.experiment.report import unseen_rows, write_table

    run = _run("/o/sv", [0, 1])  # attempt 0 of each pile succeeds, attempt 1 misses
    for r, source, target in zip(run.records, ("missing_depth", "missing_depth", "map", "missing_depth"),
                                 ("mug", None, "mug", "box")):
        r.update(source=source, target_object=target, executable=target == "mug")
    for p in run.piles:
        p["materials"] = {"mug": "transparent", "box": "black"}
    (row,) = unseen_rows([run])
    assert (row["attempts"], row["executable"], row["successes"]) == (3, 1, 1)
    assert (row["on_transparent"], row["on_black"], row["on_nothing"], row["on_matte"]) == (1, 1, 1, 0)
    md, _ = write_table([run], tmp_path)
    assert "| Single viewpoint | 3 | 1 | 33 | 0 | 1 | 1 | 0 | 1 |" in md.read_text()
    assert unseen_rows([_run("/o/plain", [0])]) == []  # nothing grasped that way: no table
