# @package _global_
# Perfect perception (perception=oracle) with MVP at the default gamma = 0.2.
defaults:
  - override /controller: mvp
  - override /perception: oracle
controller:
  gamma: 0.2
