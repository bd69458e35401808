# @package _global_
# benchmarks/damping_sensitivity.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  ratios: [0.13, 0.3, 0.6, 1.0, 1.5]  # joint damping ratios zeta (robot.damping_ratio, -)
  samples: 48                         # uniform random p, each rolled out on every throw condition
  seed: 0                             # seed of the random p
  report_dir: reports/benchmarks      # damping_sensitivity.{md,json} go here (relative: to the repository root)
