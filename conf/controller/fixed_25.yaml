# Fixed data collection baseline (Morrison et al. 2019, Sec. V-B): one turn of a spiral over the
# descent with a constant vertical share, 25 evenly spaced views.
_target_: mvp_tasks.planning.baselines.FixedSpiralPolicy
n_views: 25
z_max_m: ${arm.z_max_m}
z_min_m: ${arm.z_min_m}
radius_m: 0.12            # the spiral's outer radius about the start; its path fits 52 views
turns: 1.0
control_period_s: ${arm.control_period_s}
speed_mps: ${arm.speed_mps}
