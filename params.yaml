robot:
  length_m: 0.44
  base_width_m: 0.1
  tip_width_m: 0.03
  delta_theta_deg: 30.0
  thickness_m: 0.015
  density_kg_m3: 1210.0
  hole_fraction_base: 0.9
  hole_fraction_tip: 0.5
  clamped_units: 1
  stroke_mm: 320.0
  tendon_max_force_n: 110.0
  servo_position_gain_n_per_m: 110000.0
  servo_reflected_mass_kg: 1.0
  stiffness_profile_s:
  - 0.0
  - 0.672
  - 0.857
  - 0.956
  stiffness_profile_nm_per_rad:
  - 0.404
  - 0.232
  - 0.285
  - 0.285
  damping_ratio: 0.13
  joint_limit_fraction: 1.0
  channel_closure_margin_deg: 6.0
  n_body_samples: 20
object:
  radius_m: 0.015
  height_m: 0.03
  mass_kg: 0.02
  table_friction: 0.3
  contact_friction: 0.7
  linear_damping_ns_per_m: 0.01
sim:
  timestep_s: 0.002
  integrator: implicitfast
  solver: Newton
  cone: elliptic
  impratio: 10.0
  iterations: 50
  slack_fraction: 0.5
  contact_timeconst_s: 0.01
  limit_timeconst_s: 0.004
objective:
  w_wrap: 1.0
  w_gap: 20.0
  w_dir: 50.0
  w_vel: 150.0
  delta: 0.001
  failure_penalty: 200.0
  wrap_either_way: true
  speed_hinge: true
  speed_margin: 0.1
  direction_angle: true
  w_hold: 0.0
  hold_window_s: 0.1
success:
  near_distance_m: 0.045
  min_coverage_deg: 240.0
  min_units_in_contact: 3
  push_force_n: 0.1
  push_directions: 8
  push_duration_s: 0.5
  max_push_displacement_m: 0.015
  max_direction_error_deg: 5.0
  min_hold_fraction: 0.0
  verify_timestep_divisor: 4
  verify_worst_cost: false
actuation:
  phase_width: 0.04
  bounds:
    b0:
    - 0.0
    - 1.0
    beta:
    - -4.0
    - 4.0
    s0:
    - -1.0
    - 1.0
    gamma:
    - -4.0
    - 4.0
    kappa:
    - 0.0
    - 2.0
    epsilon:
    - -0.5
    - 0.5
    k_w:
    - 1.0
    - 20.0
    c_w:
    - 0.1
    - 0.9
    rho:
    - -2.0
    - 2.0
    a:
    - -1.0
    - 1.0
  motor:
    command_rate_hz: 100.0
    rate_limit_mm_s: 80.0
optimizer:
  name: cmaes
  sigma0: 0.2
  popsize: 16
  stall_generations: 15
  restart_kick: 0.0
  restart_popsize_factor: 2.0
  budget: 1500
  stop_on_success: true
refiners:
  cmaes:
    _target_: spirob_olr.optim.registry.cmaes_refiner
    _partial_: true
    popsize: 16
    stall_generations: 15
    restart_kick: 0.0
    restart_popsize_factor: 2.0
  de:
    _target_: spirob_olr.optim.baselines.refine_de
    _partial_: true
    popsize: 16
  nelder_mead:
    _target_: spirob_olr.optim.baselines.refine_nelder_mead
    _partial_: true
  spsa:
    _target_: spirob_olr.optim.baselines.refine_spsa
    _partial_: true
    alpha: 0.602
    gamma: 0.101
  turbo:
    _target_: spirob_olr.optim.turbo.refine_turbo
    _partial_: true
    popsize: 16
    n_candidates: null
    max_train: 256
    success_tolerance: 3
    failure_tolerance: null
    length_min: 0.0078125
    length_max: 1.6
  ws_cmaes:
    _target_: spirob_olr.optim.registry.ws_cmaes_refiner
    _partial_: true
    popsize: 16
    gamma: 0.1
    alpha: 0.1
model:
  hidden_sizes:
  - 128
  - 128
  activation: silu
  learning_rate: 0.003
  weight_decay: 0.0001
  max_epochs: 400
  early_stopping_patience: 50
  batch_size: 32
  val_fraction: 0.15
  seed: 0
  mirror_augment: true
  successes_only: true
  start: nearest_mirror
  start_candidates: 8
profile:
  name: quick
  settings:
  - grasp
  - throw135
  - throw45
  - throw90
  grasp:
    n_train: 48
    n_test: 30
    train_seed: 1
    test_seed: 2
    expert_budget: 1000
    refine_budget: 1000
  throw:
    n_train: 10
    n_test: 8
    train_seed: 3
    test_seed: 4
    expert_budget: 1500
    refine_budget: 1500
  expert_stop_on_success: true
  baselines:
    methods:
    - de
    - spsa
    - turbo
    - nelder_mead
    - ws_cmaes
    - nearest_cmaes
    settings:
    - grasp
    n_test: 4
  ablations:
    names:
    - nearest_start
    - nearest_mirror_start
    - no_wrap
    - no_gap
    - no_nn
    n_test: 6
    cost_start: mlp
tracking:
  store: mlflow.db
  experiment: spirob-olr
parallel:
  backend: loky
  n_jobs: 1
  nthread: 2
  scheduler_address: null
hardware:
  backend: sim
  dry_run: false
  n_jobs: 2
  real_video_dir: null
  trials:
    n_grasp: 30
    n_throw_per_direction: 10
    successful_only: true
  obstacle:
    fraction: 0.34
    radius_m: 0.015
    clearance_m: 0.05
    budget: 200
  video:
    keep_per_setting: 2
  export:
    rate_hz: 100.0
    max_rate_mm_s: 80.0
    fine_samples_per_period: 20
    settle_s: 0.5
  camera:
    width_px: 320
    height_px: 320
    fps: 100.0
    execution_fps: 100.0
    post_roll_s: 1.0
    grid_spacing_m: 0.02
    grid_line_width_m: 0.0015
    height_m: 1.3075
    grid_node_xz_m:
    - 0.0
    - 0.17
    image_right_xz:
    - 1.0
    - 0.0
    image_down_xz:
    - 0.0
    - 1.0
    quality: 9
  tracker:
    object_hue_deg:
    - 180.0
    - 230.0
    robot_hue_deg:
    - 15.0
    - 60.0
    min_saturation: 0.35
    min_value: 0.7
    object_height_m: 0.0225
    robot_height_m: 0.015
    contact_tolerance_m: 0.004
    fit_window_s: 0.05
    slide_tolerance_m: 0.0015
    min_release_travel_m: 0.003
    grasp_hold_s: 0.3
  dynamixel:
    port: /dev/ttyUSB0
    baudrate: 1000000
    ids:
    - 1
    - 2
    spool_radius_m: 0.01
    ticks_per_rev: 4096
    direction:
    - 1
    - -1
    zero_at_open: true
    zero_ticks:
    - 0
    - 0
    operating_mode: 4
    addr_operating_mode: 11
    addr_torque_enable: 64
    addr_goal_position: 116
    addr_present_position: 132
seed: 0
horizon_s: 3.5
solve:
  x_m: -0.12
  z_m: 0.2
  out: outputs/solve
settings:
  grasp:
    task: grasp
  throw135:
    task: throw
    direction_deg: 135.0
    v_min_mps: 0.18
  throw45:
    task: throw
    direction_deg: 45.0
    v_min_mps: 0.32
  throw90:
    task: throw
    direction_deg: 90.0
    v_min_mps: 0.24
workspace:
  x_range_m:
  - -0.228
  - 0.227
  z_range_m:
  - -0.1
  - 0.45
