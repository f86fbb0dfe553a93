# Multi-View Picking (Morrison et al. 2019, Sec. IV): utility U = E[I] - gamma * r(p).
# Sweep with: python scripts/run.py -m controller=mvp controller.gamma=0.0,0.1,0.2
# Heights and speed are the arm's (arm.z_max_m, arm.z_min_m, arm.speed_mps, arm.control_period_s).
_target_: mvp_tasks.planning.mvp.MVPPolicy
gamma: 0.2                   # the authors' dist_from_best_gain
z_max_m: ${arm.z_max_m}
z_min_m: ${arm.z_min_m}
fov_rad: null                # null: the detector's field of view, set at run time from the sensor's K
                             # and the GG-CNN crop (300 px of 640 x 480 at 58 deg: 0.667 rad)
window_m: 0.1                # radius of the local window the next viewpoint is chosen in (authors' code)
distance_scale_m: 0.15       # unit of the cost's distance (authors' code)
cost_ramp_m: 0.15            # the cost's height factor reaches 1 this far below z_max_m (authors': 0.55 -> 0.40 m)
min_descent_share: 0.3       # smallest |v_z| (0: the authors' law, which stalls the descent; see README departures)
control_period_s: ${arm.control_period_s}
speed_mps: ${arm.speed_mps}
information_border: reflect  # E[I]: the authors' blur with a reflecting border | inside: pickable cells only
