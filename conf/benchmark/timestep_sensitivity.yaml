# @package _global_
# benchmarks/timestep_sensitivity.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  samples: 144                        # uniform random p, each rolled out on every condition
  timesteps_s: [0.0005, 0.001, 0.002, 0.003]  # candidate timesteps dt (s), each against dt / 4
  seed: 0                             # seed of the random p (seed + 1: the floor's perturbation signs)
  floor_perturbation: 1.0e-9          # the floor columns move each p by this fraction of its box width
  report_dir: reports/benchmarks      # timestep_sensitivity.{md,json} go here (relative: to the repository root)
