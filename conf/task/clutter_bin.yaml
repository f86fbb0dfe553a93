# ClutterBin-v1: the bin, the robot and the pile. Object set and sensor come from their groups.
_target_: mvp_tasks.tasks.make_env
env_id: ClutterBin-v1
num_objects: 20
num_adversarial: null      # null: half of num_objects
wave_size: 4               # objects dropped together while the pile is built
max_respawns: 5            # drops again of an object that left the bin before it is removed
wrist_shader: depth        # the wrist camera renders position only (same depth as SAPIEN's minimal pack, without its lighting pass) | minimal
drop_bin_wall_height_m: 0.10  # the drop bin's walls (the pick bin's are 5 cm): what is delivered stays in it
