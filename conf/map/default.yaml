# The grid map M (Morrison et al. 2019, Sec. IV-A and Table I): 68 x 68 cells of 5 mm over the
# 0.30 m bin, 10 quality bins x 18 angle bins, every joint bin starting at one count.
_target_: mvp_tasks.mapping.grid_map.GridMap
spec:
  _target_: mvp_tasks.mapping.grid_map.GridSpec
  center_xy: [0.0, 0.0]    # world metres: the bin floor's centre
  size_m: 0.34
  cell_size_m: 0.005
  quality_bins: 10
  angle_bins: 18
  prior_count: 1.0
edge_cells: 1              # border rings best_grasp never picks (authors' code; 4 = the 2 cm past the bin's walls)
failure_sigma_m: 0.0075    # failure map (authors' code): new = decay * old + gain * Gaussian of this sigma, peak 1
failure_decay: 0.5
failure_gain: 0.5
selection: observed        # rank cells by their observations' mean quality (Eq. 2, no prior) | prior (authors' code)
min_observations: 5        # observed: a cell needs this many observations to be picked ...
min_width_m: 0.005         # ... and a mean width of at least this (floor pixels have ~0)
outside_points: clip        # a point past the map: onto the nearest border cell (authors' code) | drop
angle_rule: axial_mean     # a picked cell's angle: quality-weighted axial mean of its bins (authors' code) | mode
view_weighting: pixels     # every point counts the same in a picked cell's statistics (authors' code) | per_view (each view once per cell)
