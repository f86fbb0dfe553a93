# @package _global_
# python scripts/sensor_figure.py [pile=0] [heights=[0.5,0.25]] [out=docs/images/d435_materials.png]
# One pile of the experiment's world seen by its sensor from each height above the bin's centre.
defaults:
  - /task: clutter_bin
  - /objects: procedural
  - /sensor: d435_crop
  - _self_

pile: 0                    # pile 0 of seed 0 holds two black and two transparent household objects
seed: 0                    # experiment.seed the pile seeds derive from
heights: [0.5, 0.25]       # camera heights above the bin floor (m), straight above its centre
out: docs/images/d435_materials.png
