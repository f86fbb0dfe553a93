# The Panda of ClutterBin-v1: Cartesian velocity reaching of the wrist camera, then a grasp
# whose motions are timed with TOPP-RA. The env is passed at run time:
#   arm = hydra.utils.instantiate(cfg.arm, env=env)
_target_: mvp_tasks.arm.panda.PandaArm
# reaching (Morrison et al. 2019): 0.1 m/s at 10 Hz, camera from 0.5 m down to 0.2 m
speed_mps: 0.1
control_period_s: 0.1
z_max_m: 0.5
z_min_m: 0.2
start_xy_m: [0.0, 0.0]
start_jitter_m: 0.05          # the start is jittered by N(0, 5 cm) per axis, seeded (authors' code)
start_jitter: normal          # normal | uniform (+-start_jitter_m)
workspace_half_xy_m: 0.15     # the camera stays over the 30 cm bin
# grasping
pregrasp_height_m: 0.05
approach_speed_mps: 0.1       # the TCP's top speed from the last view to the pre-grasp (Table I's 0.1 m/s); null: joint limits only
grasp_width_margin_m: 0.01    # the fingers open to the asked width + this (authors' code: + 0), one 5 mm cell clear of each contact, or wider (opening_fallback)
max_opening_m: 0.08           # the Panda hand's full opening
opening_fallback: steps       # a finger at width + margin would come down on something: 1 cm wider at a time (steps) | fully open (full) | not at all (none)
min_tcp_height_m: 0.012       # the fingertips reach ~1 cm below the TCP
lift_height_m: 0.25
release_height_m: 0.15        # lowered over the drop bin before the release (from 0.25 m, objects bounce out)
retreat_after_release: true   # back up to lift_height_m before the delivery is judged: what hangs on a finger is stuck, what rests is delivered
open_before_approach: false   # true: the fingers take the grasp's opening before the move to the pre-grasp (authors' code); false: at the pre-grasp
velocity_scale: 0.5           # of the Panda's joint velocity limits, for the timed motions
acceleration_scale: 0.5       # of the Panda's joint acceleration limits
gripper_speed_mps: 0.1        # rate of change of the opening
collision_force_n: 50.0       # robot vs bins/ground: abort the motion ("collision")
contact_stop_force_n: 20.0    # the descent stops on pressing an object this hard
squeeze_m: 0.01               # closed, each finger presses 1000 N/m x (half the width + this): 25 N on a 3 cm object
settle_timeout_s: 1.0
avoid_walls: true             # raise grasps so that the 20 cm hand and its fingers clear walls, floor and surface
wall_clearance_m: 0.005       # above the walls and the floor
surface_parts: hand           # what must clear the observed surface: hand | fingers (the palm may push objects aside)
surface_give_m: 0.0           # ... or may press this far into it (the ground truth's labels let it press 1 cm)
# pushing (experiment.recovery=push): the closed fingertips press on an object and drag it
push_speed_mps: 0.05          # the drag's top TCP speed
push_press_m: 0.005           # the drag runs this far below where the fingertips met the object
seed: 0                       # start-jitter stream; the pick loop reseeds it per pile
