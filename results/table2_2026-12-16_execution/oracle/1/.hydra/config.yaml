task:
  _target_: mvp_tasks.tasks.make_env
  env_id: ClutterBin-v1
  num_objects: 20
  num_adversarial: null
  wave_size: 4
  max_respawns: 2
objects:
  _target_: mvp_tasks.objects.procedural.ProceduralObjectSet
  library_size: 40
  library_seed: 0
sensor:
  _target_: mvp_tasks.sensors.depth.D435Depth
  width: 300
  height: 300
  fov_y_deg: 38.2166
  min_range_m: 0.15
  max_range_m: 3.0
  disparity_noise_px: 0.08
  baseline_m: 0.05
  stereo_focal_px: 385.0
  edge_threshold_m: 0.01
  edge_dropout: 0.6
  random_dropout: 0.002
perception:
  _target_: mvp_tasks.perception.oracle.OracleGraspPredictor
  crop_size: 300
  occlusion_tolerance_m: 0.01
map:
  _target_: mvp_tasks.mapping.grid_map.GridMap
  spec:
    _target_: mvp_tasks.mapping.grid_map.GridSpec
    center_xy:
    - 0.0
    - 0.0
    size_m: 0.34
    cell_size_m: 0.005
    quality_bins: 10
    angle_bins: 18
    prior_count: 1.0
  edge_cells: 4
  failure_sigma_m: 0.01
  failure_decay: 0.5
  selection: observed
  min_observations: 5
  min_width_m: 0.005
controller:
  _target_: mvp_tasks.planning.mvp.MVPPolicy
  gamma: 0.0
  z_max_m: 0.5
  z_min_m: 0.2
  fov_rad: null
  window_m: 0.1
  distance_scale_m: 0.15
  min_descent_share: 0.3
  control_period_s: 0.1
  speed_mps: 0.1
  ignore_map_border: true
arm:
  _target_: mvp_tasks.arm.panda.PandaArm
  speed_mps: 0.1
  control_period_s: 0.1
  z_max_m: 0.5
  z_min_m: 0.2
  start_xy_m:
  - 0.0
  - 0.0
  start_jitter_m: 0.05
  workspace_half_xy_m: 0.15
  pregrasp_height_m: 0.05
  grasp_width_margin_m: 0.02
  max_opening_m: 0.08
  min_tcp_height_m: 0.012
  lift_height_m: 0.25
  release_height_m: 0.15
  velocity_scale: 0.5
  acceleration_scale: 0.5
  gripper_speed_mps: 0.1
  collision_force_n: 50.0
  contact_stop_force_n: 20.0
  settle_timeout_s: 1.0
  avoid_walls: true
  wall_clearance_m: 0.005
  surface_parts: hand
  seed: 0
experiment:
  _target_: mvp_tasks.experiment.pick_loop.ExperimentSettings
  piles: 6
  seed: 0
  max_attempts: null
  max_consecutive_failures: 5
  min_quality: 0.1
  max_reach_steps: 200
  grasp_depth_m: 0.02
  grasp_candidates: 1000
  min_grip_depth_m: 0.015
  attempt_unexecutable: false
  judge_grasps: true
  record_video: false
  torch_threads: 1
output_dir: ${hydra:runtime.output_dir}
