# @package _global_
# A row beyond the paper: the single_view baseline (variant=single_view), and a push when no
# grasp is left (experiment.recovery).
defaults:
  - override /controller: single_view

arm:
  start_jitter_m: 0.0
experiment:
  recovery: push
