"""label_pile time, the committed labeller (labels_old.py: `git show fc54184:mvp_tasks/perception/train/labels.py`) against the working tree's, on
the settled piles 0-5, alternating, medians of 3 calls each; and the grasps and objects each finds."""
import sys, time, numpy as np
sys.path.insert(0, __import__("os").path.dirname(__import__("os").path.abspath(__file__)))
import labels_old
from hydra import compose, initialize_config_dir
from mvp_tasks.cli import CONF_DIR
from mvp_tasks.experiment.app import build
from mvp_tasks.perception.train import labels as labels_new
from mvp_tasks.perception.train.solids import BinSpec
with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
    app = compose("config", overrides=["perception=oracle", "output_dir=/tmp/lt"])
world, settings = build(app)
env = world.env.unwrapped
rule = world.ground_truth.rule
b = BinSpec(inner_m=env.BIN_INNER_M, wall_height_m=env.BIN_WALL_HEIGHT_M)
tot = {"old": [], "new": []}
for pile in range(6):
    world.env.reset(seed=settings.pile_seed(pile))
    parts, poses = [m.collision_parts for m in env.object_models], env.object_poses().astype(np.float64)
    res = {}
    for name, mod in (("old", labels_old), ("new", labels_new)) * 3:
        t = time.perf_counter(); g = mod.label_pile(parts, poses, np.random.default_rng(0), bin_spec=b, rule=rule)
        res.setdefault(name, []).append(time.perf_counter() - t); res[name + "_g"] = g
    for name in ("old", "new"):
        tot[name].append(np.median(res[name]))
    print(pile, {n: f"{1e3*np.median(res[n]):.0f} ms, {len(res[n+'_g'])} grasps, {len(np.unique(res[n+'_g'].object_index))} objects" for n in ("old", "new")}, flush=True)
print({n: f"median over piles {1e3*np.median(v):.0f} ms" for n, v in tot.items()})
