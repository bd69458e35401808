# The hardware protocol (stage hardware_run, `spirob-olr hardware ...`) on the digital twin: MuJoCo
# executes the exported 100 Hz files and its overhead camera films them over a cutting-mat grid.
defaults:
  - /schema/hardware@_here_  # the keys and types (spirob_olr.schema)
  - _self_

backend: sim          # sim (the twin) | dynamixel (see hardware/dynamixel.yaml)
dry_run: false        # dynamixel: open no port, send nothing, log the ticks that would go out
n_jobs: 2             # trials the stage runs in parallel (processes); rendering is single-threaded
real_video_dir: null  # a real run's videos <trial_id>.mp4: evaluated beside the twin when set
trials:               # the first N refined records of each setting (the paper: 50 grasps, 10 per direction)
  n_grasp: 30             # every refined success of the quick profile (29 of its 30 grasps); a trial takes about 10 s (results/hardware/timing.json)
  n_throw_per_direction: 10   # the paper's count, capped by the quick profile's refined successes (8 tests each)
  successful_only: true   # skip records whose refinement failed in simulation
obstacle:             # grasps with a stationary cylinder beside the target, re-refined with it in place
  fraction: 0.34      # share of the grasp trials (rounded): 2 of 6
  radius_m: 0.015
  clearance_m: 0.05   # free gap between the surfaces (at 0.02 m re-refinement rarely found a grasp)
  budget: 200         # CMA-ES rollouts from the record's p (1 when the p already succeeds)
video:                # which trial videos stay on disk; every one is rendered and evaluated all the same
  keep_per_setting: 2 # the first N trials of each setting keep video.mp4 and clip.mp4, the others' are deleted
export:
  rate_hz: 100.0          # the paper's command rate
  max_rate_mm_s: 80.0     # the paper's tendon displacement rate limit
  fine_samples_per_period: 20  # resolution of the peak-rate estimate behind the rescale factor
  settle_s: 0.5           # hold after the lead-in from slack to the profile's first value
camera:               # the twin's overhead camera (the MJCF "overhead" camera) and the mat it calibrates from
  width_px: 320
  height_px: 320
  fps: 100.0              # validation clips (unscaled rollouts, fast releases) and `spirob-olr render`
  execution_fps: 100.0    # executions of exported trials: with the motors simulated every file lasts 6 s (a
                          # 0.4 m/s release slides 2-3 frames at 25 fps; docs/decisions.md, 2026-12-22)
  post_roll_s: 1.0        # executions are filmed on after the file's last command, motors holding it (the video
                          # only: the verdict is the file's). A released object slides v / (mu g) to rest: 0.07-0.34 s
                          # at 0.2-1 m/s with mu = object.table_friction = 0.3; 1 s adds rest frames (the judge works
                          # back from the rest) and the robot settling on its held command
  grid_spacing_m: 0.02
  grid_line_width_m: 0.0015
  height_m: 1.3075        # above the table surface
  grid_node_xz_m: [0.0, 0.17]   # the grid node under the image centre
  image_right_xz: [1.0, 0.0]    # world direction of the image's right axis
  image_down_xz: [0.0, 1.0]     # ... and of its down axis
  quality: 9
tracker:              # video segmentation and estimates (hues in degrees, 0-360)
  object_hue_deg: [180.0, 230.0]
  robot_hue_deg: [15.0, 60.0]
  min_saturation: 0.35
  min_value: 0.7          # above the shaded side of the cylinder: the object's top face only
  object_height_m: 0.0225 # its top face above the table (parallax)
  robot_height_m: 0.015
  contact_tolerance_m: 0.004
  fit_window_s: 0.05
  slide_tolerance_m: 0.0015
  min_release_travel_m: 0.003
  grasp_hold_s: 0.3
dynamixel:            # used by backend dynamixel only
  port: /dev/ttyUSB0
  baudrate: 1000000
  ids: [1, 2]             # left, right
  spool_radius_m: 0.01
  ticks_per_rev: 4096
  direction: [1, -1]      # +1 / -1: which way each motor reels in
  zero_at_open: true      # the positions read at start are slack (0 mm)
  zero_ticks: [0, 0]
  operating_mode: 4       # extended position: a 320 mm stroke is ~5 spool turns
  addr_operating_mode: 11
  addr_torque_enable: 64
  addr_goal_position: 116
  addr_present_position: 132
