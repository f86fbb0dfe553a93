# @package _global_
# Ablation of the single_view row: one view from the jittered start of the other rows, grasped
# from the grid map (its selection rule and failure map) instead of the detector's best pixel.
defaults:
  - override /controller: single_view
  - override /map: default
