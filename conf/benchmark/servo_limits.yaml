# @package _global_
# benchmarks/servo_limits.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  samples: 48                          # random p per configuration (a third co-contracted)
  seed: 0
  timesteps_s: [0.0005, 0.001, 0.002]  # each at the configured closure margin
  margins_deg: [0.0, 1.5, 3.0, 6.0]    # robot.channel_closure_margin_deg, each at the configured timestep
  report_dir: reports/benchmarks       # servo_limits.{md,json} go here (relative: to the repository root)
