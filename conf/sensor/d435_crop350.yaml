# The authors' view (dougsm/mvp_grasp, cfg/mvp_grasp.yaml: crop_size 350, fov 65.5 deg over 480 rows):
# the centre 350 x 350 of a 640 x 480 D435 depth image at the real camera's ~385 px focal length
# (48.9 deg across the crop, 0.45 m at 0.5 m), which GG-CNN resizes to its 300 px input.
# Use with perception.crop_size=350 (the shipped detector was trained on 300 px crops at full
# resolution: this scale is 0.86 of its training scale):
# python scripts/run.py sensor=d435_crop350 perception.crop_size=350
defaults:
  - d435
  - _self_

width: 350
height: 350
fov_y_deg: 48.888           # 2 atan(175 / 385)
