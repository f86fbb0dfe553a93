_target_: nearest_surface.NearestSurface
depth_range_m: 0.1
width_px: 60.0
