"""Fill the drop bin as the pick loop does: each of a pile's 20 objects, in turn, let go from the
release pose over the drop bin's centre (its centre 12 cm up, a random orientation), settled for
1.5 s. Prints how many of the released objects are in the drop bin after each release, per
geometry (inner size, wall height) and pile seed."""
import sys, json
import gymnasium as gym
import numpy as np
from scipy.spatial.transform import Rotation

import mvp_tasks.tasks  # noqa: F401
from mvp_tasks.tasks.clutter_bin import ClutterBinEnv
from mvp_tasks.sensors.depth import IdealDepth

inner, wall = float(sys.argv[1]), float(sys.argv[2])
seeds = [int(s) for s in sys.argv[3].split(",")]
ClutterBinEnv.DROP_BIN_INNER_M = inner
env = gym.make("ClutterBin-v1", num_objects=20, sensor=IdealDepth(), drop_bin_wall_height_m=wall)
out = {}
for seed in seeds:
    env.reset(seed=seed)
    base = env.unwrapped
    rng = np.random.default_rng(seed)
    cx, cy = base.DROP_BIN_CENTER_XY
    kept = []
    for k in range(len(base.objects)):
        q = Rotation.random(random_state=rng.integers(1 << 31)).as_quat()  # x y z w
        xy = np.array([cx, cy]) + rng.normal(0, 0.01, 2)
        base._set_pose(base.objects[k], [xy[0], xy[1], 0.12], [q[3], q[0], q[1], q[2]])
        base.step_physics(150)
        kept.append(int(sum(base.is_in_drop_bin(i) for i in range(k + 1))))
    out[seed] = kept
    print(inner, wall, seed, "lost", k + 1 - kept[-1], kept, flush=True)
env.close()
