# No-exploration baseline (Morrison et al. 2019, Sec. V-B): descend toward the current best
# grasp (Gualtieri et al.'s "align with the best grasp").
_target_: mvp_tasks.planning.baselines.NoExplorationPolicy
z_max_m: 0.5
z_min_m: 0.2
window_m: 0.1             # horizontal share = distance to the grasp / window_m (capped)
min_descent_share: 0.3
control_period_s: 0.1
speed_mps: 0.1
views: all               # all: observe every step (the baseline); first: only at the start (an ablation)
