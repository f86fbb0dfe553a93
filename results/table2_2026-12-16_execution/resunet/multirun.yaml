hydra:
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: /tmp/w/results/table2_2026-12-16_execution/resunet
    subdir: ${hydra.job.num}
  launcher:
    _target_: hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher
    n_jobs: 2
    backend: loky
    prefer: processes
    require: null
    verbose: 0
    timeout: null
    pre_dispatch: 2*n_jobs
    batch_size: auto
    temp_folder: null
    max_nbytes: null
    mmap_mode: r
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params:
      variant: mvp_g000,mvp_g005,mvp_g010,mvp_g020,mvp_g030,mvp_g040,mvp_g050,mvp_g060,mvp_g070,single_view,no_exploration,fixed_25,fixed_50
  help:
    app_name: ${hydra.job.name}
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: '${hydra.help.header}

      == Configuration groups ==

      Compose your configuration from those groups (group=option)


      $APP_CONFIG_GROUPS


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      ${hydra.help.footer}

      '
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.sweep.dir=/tmp/w/results/table2_2026-12-16_execution/resunet
    task:
    - experiment=table2
    - experiment.piles=6
    - sensor=d435_crop
    - experiment.judge_grasps=true
    - variant=single_view,no_exploration,mvp_g000,mvp_g020
  job:
    name: run
    chdir: null
    override_dirname: experiment.judge_grasps=true,experiment.piles=6,experiment=table2,sensor=d435_crop,variant=single_view,no_exploration,mvp_g000,mvp_g020
    id: ???
    num: ???
    config_name: config
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys: []
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /tmp/w/wt1
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /tmp/w/wt1/conf
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: ???
    choices:
      variant: null
      experiment: table2
      arm: panda
      controller: mvp
      map: default
      perception: ggcnn
      sensor: d435_crop
      objects: procedural
      task: clutter_bin
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: local_parallel
      hydra/output: default
  verbose: false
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
  _target_: mvp_tasks.perception.ggcnn.GGCNNPredictor
  weights: null
  network: null
  crop_size: 300
  out_size: 300
  num_threads: null
  device: cpu
  sigma_quality: 2.0
  sigma_angle: 1.0
  sigma_width: 1.0
  precision: auto
  retain_heap: true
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
  gamma: 0.1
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
