"""Match grasp trials to their ground-truth grasps; success by where the labelled contacts lie
relative to the executed fingertips."""
import gzip, json, sys, numpy as np
from collections import defaultdict
from hydra import compose, initialize_config_dir
from mvp_tasks.cli import CONF_DIR
from mvp_tasks.experiment.app import build
trials = [json.loads(l) for l in gzip.open(sys.argv[1], 'rt')]
with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
    app = compose("config", overrides=["perception=oracle", "output_dir=/tmp/bowlgt"])
world, settings = build(app)
gt = world.ground_truth
out = []
by_pile = defaultdict(list)
for t in trials: by_pile[t['pile']].append(t)
for pile in sorted(by_pile):
    gt.recomputations = pile % 6   # each trial process ran 6 piles, one computation each
    world.env.reset(seed=settings.pile_seed(pile))
    g = gt.grasps()
    sp = np.round(g.surface_point_m, 4)
    for t in by_pile[pile]:
        d = np.abs(sp - np.array(t['grasp']['surface_xyz'])).sum(1) + np.abs(g.width_m - t['grasp']['width_m'])
        i = int(np.argmin(d))
        if d[i] > 2e-4:
            print('no match', pile, t['trial'], d[i]); continue
        tip = t['grasp']['surface_xyz'][2] - 0.01 + t['raised_m'] - 0.0095
        cz = g.contacts_m[i, :, 2]
        out.append({**t, 'contact_low_above_tip': float(cz.min() - tip), 'contact_high_above_tip': float(cz.max() - tip),
                    'label_tip_z': float(g.fingertip_z_m[i])})
json.dump(out, open(sys.argv[2], 'w'))
print(len(out), 'matched of', len(trials))
