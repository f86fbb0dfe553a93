# The D435 model rendering only the centre 300 x 300 of its 640 x 480 image: the same focal
# length (433 px), so exactly the pixels GG-CNN's default crop sees, for a fraction of the render
# cost (scripts/bench.py measures it).
# python scripts/run.py sensor=d435_crop
defaults:
  - d435
  - _self_

width: 300
height: 300
fov_y_deg: 38.2166          # 2 atan(150 / (240 / tan(29 deg)))
