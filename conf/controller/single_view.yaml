# Single viewpoint baseline (Morrison et al. 2019, Sec. V-B): one view from z_max centred above
# the bin, then the detector's own best pixel is grasped (no grid map, no failure map, no jitter).
# map=default after this gives the grid-map ablation (variant=single_view_map).
defaults:
  - override /map@_global_.map: single_frame

_target_: mvp_tasks.planning.baselines.SingleViewPolicy
z_max_m: ${arm.z_max_m}
z_min_m: ${arm.z_min_m}
