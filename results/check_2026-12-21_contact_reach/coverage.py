"""Ground-truth grasps and objects covered on settled piles (first state of each pile)."""
import json, sys, numpy as np
from hydra import compose, initialize_config_dir
from mvp_tasks.cli import CONF_DIR
from mvp_tasks.experiment.app import build
from mvp_tasks.fates import object_kind
with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
    app = compose("config", overrides=["perception=oracle", "output_dir=/tmp/cov"])
world, settings = build(app)
env = world.env.unwrapped
rows = []
for pile in range(int(sys.argv[1]), int(sys.argv[2])):
    world.env.reset(seed=settings.pile_seed(pile))
    g = world.ground_truth.grasps()
    kinds = sorted({object_kind(env.object_name(i)) for i in np.unique(g.object_index)})
    rows.append({"pile": pile, "grasps": len(g), "objects": int(len(np.unique(g.object_index))),
                 "covered": [env.object_name(int(i)) for i in np.unique(g.object_index)]})
    print(pile, len(g), rows[-1]["objects"], flush=True)
json.dump(rows, open(sys.argv[3], "w"))
