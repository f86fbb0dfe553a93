"""SV run that dumps, per executed attempt, the pile state and the executed grasp (pickle stream)."""
import os, pickle, sys, runpy
import numpy as np
from mvp_tasks.experiment import pick_loop
SIDE = os.environ["JUDGE_SIDE"]
original = pick_loop.judge
seen = set()
def judge(world, settings, choice):
    out = original(world, settings, choice)
    truth = world.ground_truth
    state = truth._current()
    keep = state["keep"]
    models = truth.env.object_models
    seed = int(state["pile_seed"])
    row = {"pile_seed": seed, "n": int(state["n"]), "keep": keep.copy(), "poses": state["poses"].copy(),
           "center": choice.grasp.center_xyz.copy(), "angle": float(choice.grasp.angle_rad),
           "width": float(choice.grasp.width_m), "opening": float(choice.opening_m),
           "target": out.target_object if out else None,
           "map_heights": world.grasp_map.mean_height().copy()}
    if seed not in seen:
        seen.add(seed)
        row["parts"] = [m.collision_parts for m in models]
    with open(SIDE, "ab") as f:
        pickle.dump(row, f)
    return out
pick_loop.judge = judge
sys.argv = ["/work/main/scripts/run.py"] + sys.argv[1:]
runpy.run_path("/work/main/scripts/run.py", run_name="__main__")
