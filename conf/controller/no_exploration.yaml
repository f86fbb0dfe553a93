# No-exploration baseline (Morrison et al. 2019, Sec. V-B): descend toward the current best
# grasp (Gualtieri et al.'s "align with the best grasp").
_target_: mvp_tasks.planning.baselines.NoExplorationPolicy
z_max_m: ${arm.z_max_m}
z_min_m: ${arm.z_min_m}
window_m: 0.1             # horizontal share = distance to the grasp / window_m (capped)
min_descent_share: 0.3
control_period_s: ${arm.control_period_s}
speed_mps: ${arm.speed_mps}
views: all               # all: observe every step (the baseline); first: only at the start (an ablation)
