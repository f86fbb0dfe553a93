import json, pickle, sys, itertools
import numpy as np
from dataclasses import replace
from mvp_tasks.perception.train import labels as L
from mvp_tasks.perception.train.solids import BinSpec, make_solid, pose_matrix, scene_height_map
from mvp_tasks.datatypes import ExecutionRule, GridSpec, HeightField
from mvp_tasks.arm.clearance import HandShape, grasp_heights
from mvp_tasks.arm.tuning import WALL_MARGIN_M
from mvp_tasks.experiment.judge import match_ground_truth

def load(part):
    rows, parts = [], {}
    with open(f"/work/scratch/lab/dump_{part}.pkl", "rb") as f:
        while True:
            try: r = pickle.load(f)
            except EOFError: break
            if "parts" in r: parts[r["pile_seed"]] = r.pop("parts")
            rows.append(r)
    recs = [json.loads(l) for l in open(f"/work/scratch/lab/sv_dump_{part}/results.jsonl")]
    recs = [r for r in recs if "success" in r and r.get("grasp_valid") is not None]
    n = min(len(rows), len(recs))
    for r, rec in zip(rows[:n], recs[:n]):
        assert r["target"] == rec.get("target_object")
        r["success"] = bool(rec["success"]); r["map_executable"] = rec.get("executable")
        r["parts"] = parts[r["pile_seed"]]
    return rows[:n]

rows = load(sys.argv[1])
BIN = BinSpec()
hand = HandShape.load()
MAPGRID = GridSpec(size_m=0.34, cell_size_m=0.005)

def fields(hmap):
    n = hmap.top.shape[0]
    grid1 = GridSpec(center_xy=(0.0, 0.0), size_m=n * hmap.cell_m, cell_size_m=hmap.cell_m)
    top = hmap.top.T
    out = {"max1mm": HeightField(0.15, 0.05, WALL_MARGIN_M, (0.0, 0.0), top, grid1)}
    b = top.reshape(68, 5, 68, 5)
    out["mean5mm"] = HeightField(0.15, 0.05, WALL_MARGIN_M, (0.0, 0.0), b.mean(axis=(1, 3)), MAPGRID)
    out["max5mm"] = HeightField(0.15, 0.05, WALL_MARGIN_M, (0.0, 0.0), b.max(axis=(1, 3)), MAPGRID)
    return out

defs = []
defs = [("mean5mm", "hand", 0.0, 1.0), ("mean5mm", "hand", 0.0, 1.4), ("mean5mm", "hand", 0.01, 1.4),
        ("max1mm", "hand", 0.0, 1.4), ("mean5mm", "hand", 0.01, 1.0)]
results = {d: [] for d in defs}
results["old"] = []
direct = {d: [] for d in defs}
import importlib.util
spec = importlib.util.spec_from_file_location("old_labels", "/work/scratch/old/mvp_tasks/perception/train/labels.py")
old = importlib.util.module_from_spec(spec); sys.modules["old_labels"] = old; spec.loader.exec_module(old)
fresh = {}
for k, r in enumerate(rows):
    keep = r["keep"]
    parts = [r["parts"][i] for i in keep]
    poses = r["poses"][keep]
    solids = [make_solid(p, pose_matrix(q)) for p, q in zip(parts, poses)]
    hmap = scene_height_map(solids, BIN, 0.001)
    fs = fields(hmap)
    rng_seed = [0, r["pile_seed"], r["n"]]
    w = old.label_pile(parts, poses, np.random.default_rng(rng_seed), old.LabelConfig(friction_coefficient=1.4), BIN)
    results["old"].append(match_ground_truth(r["center"], r["angle"], r["opening"], w) is not None)
    first = r["n"] == 1 and r["pile_seed"] not in fresh
    if first: fresh[r["pile_seed"]] = {"old": len(np.unique(w.object_index))}
    for d in defs:
        fname, sp, tol, mu = d
        field = fs[fname]
        if tol:
            field = replace(field, heights_m=field.heights_m - tol)
        L._height_field = lambda hm, bs, field=field: field
        rule = ExecutionRule(surface_parts=sp)
        w = L.label_pile(parts, poses, np.random.default_rng(rng_seed), L.LabelConfig(friction_coefficient=mu), BIN, rule=rule)
        results[d].append(match_ground_truth(r["center"], r["angle"], r["opening"], w) is not None)
        g = grasp_heights(hand, field, r["center"][None], [r["angle"]], [r["width"]], rule)
        direct[d].append(bool(g.executable[0]))
        if first: fresh[r["pile_seed"]][d] = len(np.unique(w.object_index))
    if k % 20 == 0: print(k, flush=True)
pickle.dump({"rows": [{k: r[k] for k in ("pile_seed", "n", "success", "map_executable")} for r in rows],
             "results": results, "direct": direct, "fresh": fresh}, open(f"/work/scratch/lab/study2_{sys.argv[1]}.pkl", "wb"))
succ = np.array([r["success"] for r in rows])
mapx = np.array([bool(r["map_executable"]) for r in rows])
print("attempts", len(rows), "success", succ.sum(), "| map executable", mapx.sum(), "succ", succ[mapx].mean().round(2), "non-exec succ", succ[~mapx].mean().round(2))
def line(name, v, dx=None):
    v = np.array(v)
    s = f"{str(name):32s} valid {v.sum():3d} succ {succ[v].mean() if v.any() else 0:.0%} | invalid {(~v).sum():3d} succ {succ[~v].mean() if (~v).any() else 0:.0%}"
    if dx is not None:
        dx = np.array(dx); s += f" || direct exec {dx.sum():3d} succ {succ[dx].mean() if dx.any() else 0:.0%} | not {(~dx).sum():3d} succ {succ[~dx].mean() if (~dx).any() else 0:.0%}"
    cov = [fresh[p].get(name, -1) for p in fresh]
    return s + f" | fresh {cov}"
print(line("old", results["old"]))
for d in defs:
    print(line(d, results[d], direct[d]))
