# @package _global_
# A row beyond the paper: the single_view baseline (variant=single_view), and a push when no
# grasp is left (experiment.recovery) and a grasp where the depth keeps coming back invalid
# (experiment.grasp_missing_depth).
defaults:
  - override /controller: single_view

arm:
  start_jitter_m: 0.0
experiment:
  recovery: push
  grasp_missing_depth: true   # and grasp what the camera cannot see (mapping.missing_depth)
