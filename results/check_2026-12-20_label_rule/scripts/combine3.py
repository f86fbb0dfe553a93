import pickle, numpy as np
A = pickle.load(open("/work/scratch/lab/study3_a.pkl", "rb")); B = pickle.load(open("/work/scratch/lab/study3_b.pkl", "rb"))
succ = np.array(A["succ"] + B["succ"])
for d in A["res"]:
    v = np.array(A["res"][d] + B["res"][d])
    fresh = [c for c, n in zip(A["cov"][d] + B["cov"][d], A["n"] + B["n"])]
    print(f"{d:6s} valid {v.sum():3d} ({succ[v].mean():.0%} succeed) | invalid {(~v).sum():3d} ({succ[~v].mean():.0%} succeed) | objects with labels, mean over attempts {np.mean(A['cov'][d] + B['cov'][d]):.1f}")
