# mvp_tasks: the Hydra app's root config. One group per plugin kind; each group's file
# names its class with `_target_`, and the class's typed constructor is the schema.
defaults:
  - task: clutter_bin
  - objects: procedural
  - sensor: d435_crop         # the D435 rendering only the 300 x 300 pixels the detector sees (sensor=d435: all of them)
  - perception: ggcnn
  - map: default
  - controller: mvp
  - arm: panda
  - experiment: default
  - variant: null            # a Table II row (sets the controller): variant=mvp_g010, fixed_50, ...
  - _self_

output_dir: ${hydra:runtime.output_dir}
