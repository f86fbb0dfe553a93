"""Why the ground truth covers about half of a pile's objects: for each object of the settled piles,
the stage of label_pile at which its last contact pair is lost."""
import sys, numpy as np
from collections import Counter
from dataclasses import replace
from hydra import compose, initialize_config_dir
from mvp_tasks.cli import CONF_DIR
from mvp_tasks.experiment.app import build
from mvp_tasks.fates import object_kind
from mvp_tasks.arm.clearance import HandShape, grasp_heights
from mvp_tasks.perception.train import labels as L
from mvp_tasks.perception.train.solids import BinSpec, make_solid, pose_matrix, scene_height_map
with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
    app = compose("config", overrides=["perception=oracle", "output_dir=/tmp/why"])
world, settings = build(app)
env = world.env.unwrapped
rule0 = world.ground_truth.rule
config, hand = L.LabelConfig(), HandShape.load()
b = BinSpec(inner_m=env.BIN_INNER_M, wall_height_m=env.BIN_WALL_HEIGHT_M)
stages = Counter(); by_kind = {}
for pile in range(int(sys.argv[1]), int(sys.argv[2])):
    world.env.reset(seed=settings.pile_seed(pile))
    models, poses = env.object_models, env.object_poses().astype(np.float64)
    solids = [make_solid(m.collision_parts, pose_matrix(p)) for m, p in zip(models, poses)]
    hmap = scene_height_map(solids, b, config.height_map_cell_m)
    field = L._height_field(hmap, b, config.clearance_cell_m)
    rule = replace(rule0, surface_clearance_m=min(rule0.surface_clearance_m, -config.surface_give_m))
    rng = np.random.default_rng(0)
    for k, solid in enumerate(solids):
        pair = L._antipodal_pairs(solid, rng, config, config.max_width_m(rule))
        c1, c2 = pair["c1"], pair["c2"]
        centre = (c1 + c2) / 2
        d = (c2 - c1)[:, :2]; angle = np.mod(np.arctan2(d[:, 1], d[:, 0]), np.pi)
        if len(c1) == 0:
            stage = "no antipodal pair within 7.2 cm"
        else:
            i, j = hmap.cells(centre[:, :2]); own = hmap.owner[i, j] == k
            if not own.any():
                stage = "another object over every pair's centre"
            else:
                top = hmap.top[i, j]
                reach = own & (np.minimum(c1[:, 2], c2[:, 2]) >= top - rule.grasp_depth_m + hand.fingertip_dz - 1e-9)
                if not reach.any():
                    stage = "every uncovered pair below the fingertips"
                else:
                    idx = np.flatnonzero(reach)
                    h = grasp_heights(hand, field, np.c_[centre[idx, :2], top[idx]], angle[idx], pair["width"][idx], rule)
                    ok = h.executable & (np.minimum(c1[idx, 2], c2[idx, 2]) >= h.tcp_z_m + hand.fingertip_dz)
                    if ok.any():
                        stage = "covered"
                    elif h.executable.any():
                        stage = "raised above the contacts"
                    else:
                        hf = grasp_heights(hand, field, np.c_[centre[idx, :2], top[idx]], angle[idx], pair["width"][idx],
                                           replace(rule, surface_parts="fingers"))
                        okf = hf.executable & (np.minimum(c1[idx, 2], c2[idx, 2]) >= hf.tcp_z_m + hand.fingertip_dz)
                        if okf.any():
                            stage = "the palm or camera does not fit (the fingers would)"
                        else:  # alone in the bin, would the fingers fit? then the neighbours block them
                            alone = L._height_field(scene_height_map([solid], b, config.height_map_cell_m), b,
                                                    config.clearance_cell_m)
                            ha = grasp_heights(hand, alone, np.c_[centre[idx, :2], top[idx]], angle[idx],
                                               pair["width"][idx], replace(rule, surface_parts="fingers"))
                            oka = ha.executable & (np.minimum(c1[idx, 2], c2[idx, 2]) >= ha.tcp_z_m + hand.fingertip_dz)
                            stage = ("the fingers do not fit beside the neighbours" if oka.any()
                                     else "the fingers do not fit (walls or the object itself)")
        stages[stage] += 1
        by_kind.setdefault(object_kind(env.object_name(k)), Counter())[stage] += 1
print(dict(stages))
for kind, c in sorted(by_kind.items()):
    print(f"{kind:12s}", dict(c))
