import json, pickle, sys
import numpy as np
from dataclasses import replace
sys.argv = [sys.argv[0], sys.argv[1]]
exec(open("/work/scratch/lab/study.py").read().split("defs = []")[0])  # load rows, fields, helpers
from mvp_tasks.perception.train.labels import _antipodal_pairs, _best_per_bin, _bin_keys, WorldGrasps
L.LabelConfig.__post_init__ = lambda self: None
def antipodal_only(parts, poses, rng, config):
    solids = [make_solid(p, pose_matrix(q)) for p, q in zip(parts, poses)]
    hmap = scene_height_map(solids, BIN, 0.001)
    cs, ang, wid, obj, sc = [], [], [], [], []
    for k, s in enumerate(solids):
        pr = _antipodal_pairs(s, rng, config)
        c = (pr["c1"] + pr["c2"]) / 2; d = (pr["c2"] - pr["c1"])[:, :2]
        cs.append(c); ang.append(np.mod(np.arctan2(d[:, 1], d[:, 0]), np.pi)); wid.append(pr["width"]); obj.append(np.full(len(c), k)); sc.append(pr["score"])
    c, a, w, o, s = map(np.concatenate, (cs, ang, wid, obj, sc))
    i, j = hmap.cells(c[:, :2]); m = np.flatnonzero(hmap.owner[i, j] == o)
    keep = m[_best_per_bin(_bin_keys(o[m], c[m, :2], a[m], config), s[m])]
    n = len(keep)
    return WorldGrasps(c[keep], hmap.top[i[keep], j[keep]], a[keep], w[keep], np.full(n, 0.02), np.zeros(n), o[keep], np.zeros((n, 2, 3)))
res = {"V1_0": [], "V1_1": [], "V2_0": [], "V2_1": [], "anti": []}
cov = {k: [] for k in res}
for k, r in enumerate(rows):
    keep = r["keep"]; parts = [r["parts"][i] for i in keep]; poses = r["poses"][keep]
    solids = [make_solid(p, pose_matrix(q)) for p, q in zip(parts, poses)]
    hmap = scene_height_map(solids, BIN, 0.001); fs = fields(hmap)
    seed = [0, r["pile_seed"], r["n"]]
    anti = antipodal_only(parts, poses, np.random.default_rng(seed), L.LabelConfig())
    am = match_ground_truth(r["center"], r["angle"], r["opening"], anti) is not None
    res["anti"].append(am); cov["anti"].append(len(np.unique(anti.object_index)))
    for tol, tag in ((0.0, "0"), (0.01, "1")):
        field = fs["mean5mm"]
        if tol: field = replace(field, heights_m=field.heights_m - tol)
        L._height_field = lambda hm, bs, field=field: field
        w = L.label_pile(parts, poses, np.random.default_rng(seed), L.LabelConfig(pad_offset_m=-1.0, finger_length_m=1.0), BIN)
        res["V1_" + tag].append(match_ground_truth(r["center"], r["angle"], r["opening"], w) is not None)
        cov["V1_" + tag].append(len(np.unique(w.object_index)))
        g = grasp_heights(hand, field, r["center"][None], [r["angle"]], [r["width"]], ExecutionRule())
        res["V2_" + tag].append(bool(g.executable[0]) and am)
        cov["V2_" + tag].append(0)
    if k % 20 == 0: print(k, flush=True)
pickle.dump({"succ": [r["success"] for r in rows], "res": res, "cov": cov, "n": [r["n"] for r in rows], "pile": [r["pile_seed"] for r in rows]}, open(f"/work/scratch/lab/study3_{sys.argv[1]}.pkl", "wb"))
