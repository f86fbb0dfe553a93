# @package _global_
# python scripts/grasp_trials.py [piles=6] [pile_start=0] [per_object=2] [out=DIR] ['app=["arm.squeeze_m=0.02"]']
piles: 6                   # piles pile_start ... pile_start + piles - 1 (pile i is pile i of every Table II row)
pile_start: 0
per_object: 2              # ground-truth grasps drawn per object of a pile (fewer where it has fewer)
seed: 0                    # the draw's stream (with each pile's seed)
start_height_m: 0.2        # the camera starts this high over the grasp (the reach's final height, arm.z_min_m)
app: []                    # overrides of the experiment's config (scripts/run.py's), e.g. '["arm.squeeze_m=0.02"]' (quoted: the value holds '=')
default_labels: true       # label by the default arm's and experiment's rule (app's task. and objects. kept): the same grasps for every app
out: outputs/grasp_trials  # trials.jsonl (a line per trial, as it happens: a run into it resumes) and summary.json
