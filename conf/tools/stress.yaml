# @package _global_
# python scripts/stress.py [piles=1000] [workers=2] [out=DIR] [task.num_objects=10] [objects=mesh_dir ...]
# The pile comes from the experiment's own groups: override task.* and objects.* as for run.py.
defaults:
  - /task: clutter_bin
  - /objects: procedural
  - _self_

piles: 1000                # piles 0 ... piles - 1 of `seed` (pile i is pile i of every experiment)
seed: 0                    # experiment.seed the pile seeds derive from
workers: null              # processes; null: one per core
out: outputs/stress        # piles.jsonl (a line per pile, as it comes: a run into it resumes) and summary.json
