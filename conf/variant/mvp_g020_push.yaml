# @package _global_
# A row beyond the paper: MVP with gamma = 0.2, a push when no grasp is left (experiment.recovery)
# and a grasp where the depth keeps coming back invalid (experiment.grasp_missing_depth).
defaults:
  - override /controller: mvp
controller:
  gamma: 0.2
experiment:
  recovery: push
  grasp_missing_depth: true   # and grasp what the camera cannot see (mapping.missing_depth)
