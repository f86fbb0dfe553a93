# @package _global_
# A row beyond the paper: MVP with gamma = 0.2, and a push when no grasp is left (experiment.recovery).
defaults:
  - override /controller: mvp
controller:
  gamma: 0.2
experiment:
  recovery: push
