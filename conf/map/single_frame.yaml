# The detector's own best pixel from its latest frame, no fusion and no failure map: the paper's
# single-viewpoint baseline (Morrison et al. 2019, Sec. V-B; the authors' ggcnn_service.py).
# The grid of `spec` (as map=default's) holds the frame's surface for the hand's clearance check.
_target_: mvp_tasks.mapping.single_frame.SingleFrameGrasps
spec:
  _target_: mvp_tasks.mapping.grid_map.GridSpec
  center_xy: [0.0, 0.0]
  size_m: 0.34
  cell_size_m: 0.005
  quality_bins: 10
  angle_bins: 18
  prior_count: 1.0
edge_cells: 1              # border rings whose pixels are never picked (as map=default's)
