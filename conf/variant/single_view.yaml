# @package _global_
# Table II row: the single_view baseline as the paper ran it (Sec. V-B; the authors' code): one
# view from z_max centred above the bin, the detector's own best pixel (map=single_frame).
defaults:
  - override /controller: single_view

arm:
  start_jitter_m: 0.0
