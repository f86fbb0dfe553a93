# @package _global_
# Perfect perception (perception=oracle) from one view through the grid map: what execution allows
# when every grasp shown is right (the detector's best pixel is a poor fit for the oracle's flat
# maps, whose tied maxima argmax resolves in raster order).
defaults:
  - override /controller: single_view
  - override /map: default
  - override /perception: oracle
