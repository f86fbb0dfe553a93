# @package _global_
# python scripts/make_grasp_dataset.py out=data/grasps_v1 piles=240 views_per_pile=20 seed=0
out: ???                     # output folder (created)
piles: 80                    # number of piles (scenes)
views_per_pile: 20           # images rendered per pile
seed: 0                      # seed of viewpoints and label sampling
first_pile_seed: 1000000     # pile i is env.reset(seed=first_pile_seed + i): apart from the experiments' seeds
shard_size: 1                # piles per shard (shards hold whole piles)
sensor: d435                 # depth sensor model: d435 | ideal
num_objects: 20              # objects per pile, 1-60
min_height_m: 0.2            # lowest camera height (z_min), >= 0.1
max_height_m: 0.5            # highest camera height (z_max), <= 0.8
height_density: uniform      # uniform | inverse_square: density ~ 1/h^2, the pixels a view puts in a map cell
xy_margin_m: 0.02            # the camera's xy ranges over the bin's inner square grown by this
max_yaw_deg: 60.0            # camera yaw about world z, +-, 0-180
occlusion_tolerance_m: 0.01  # a grasp centre is visible when the depth there is within this of the object's top
resume: false                # keep shards already in out
threads: 1                   # torch / OpenCV threads
progress: true               # a progress bar on stderr
