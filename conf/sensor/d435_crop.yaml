# The D435 model rendering only the centre 300 x 300 of its 640 x 480 image: the same focal
# length (433 px), so exactly the pixels GG-CNN's default crop sees, at a third of the render
# cost. With task.wrist_shader=depth an MVP reach runs at 0.37 wall s per simulated s here
# (scripts/bench.py pick, 1 torch thread; render 7.6 ms a step).
# python scripts/run.py sensor=d435_crop
defaults:
  - d435
  - _self_

width: 300
height: 300
fov_y_deg: 38.2166          # 2 atan(150 / (240 / tan(29 deg)))
