# Intel RealSense D435-like: stereo noise growing with depth^2, edge dropout, minimum range.
_target_: mvp_tasks.sensors.depth.D435Depth
width: 640
height: 480
fov_y_deg: 58.0
min_range_m: 0.15
max_range_m: 3.0
disparity_noise_px: 0.08
baseline_m: 0.05
stereo_focal_px: 385.0
edge_threshold_m: 0.01
edge_dropout: 0.6
random_dropout: 0.002
# Challenging surfaces (mvp_tasks/sensors/materials.py; README, "The sensor and its materials"):
black_half_range_m: 0.35    # a head-on black surface keeps half its pixels from this range
black_spread: 0.25          # the spread of that threshold: keep 1 / (1 + exp(-(cos i (r_half / r)^2 - 1) / spread))
transparent_dropout: 0.5    # transparent pixels with no depth; the others read the floor behind
specular_angle_deg: 12.0    # specular pixels within this of facing the camera ...
specular_dropout: 0.9       # ... are lost with this probability
