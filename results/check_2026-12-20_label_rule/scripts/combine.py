import pickle, numpy as np
A = pickle.load(open("/work/scratch/lab/study_a.pkl", "rb")); B = pickle.load(open("/work/scratch/lab/study_b.pkl", "rb"))
rows = A["rows"] + B["rows"]
succ = np.array([r["success"] for r in rows]); mapx = np.array([bool(r["map_executable"]) for r in rows])
print(f"attempts {len(rows)} success {succ.sum()} | map executable {mapx.sum()} ({succ[mapx].mean():.0%} succeed), not {(~mapx).sum()} ({succ[~mapx].mean():.0%} succeed)")
for d in A["results"]:
    v = np.array(A["results"][d] + B["results"][d])
    s = f"{str(d):28s} valid {v.sum():3d} ({succ[v].mean():.0%} succeed) | invalid {(~v).sum():3d} ({succ[~v].mean():.0%} succeed)"
    if d in A["direct"]:
        x = np.array(A["direct"][d] + B["direct"][d])
        s += f" || executed grasp executable {x.sum():3d} ({succ[x].mean():.0%}) | not {(~x).sum():3d} ({succ[~x].mean():.0%})"
    print(s, "| fresh", [A["fresh"][p].get(d) for p in A["fresh"]] + [B["fresh"][p].get(d) for p in B["fresh"]])
