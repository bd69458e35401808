# @package _global_
# benchmarks/buckle_side.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  timesteps_s: [0.001, 0.002]    # candidate timesteps dt (s), each against dt / 4
  runs: 20                       # perturbed co-contraction runs per timestep
  command: 0.9                   # both commands held here (past the slack point at 0.5: both servos stall)
  perturbation_rad: 0.001        # std of the initial joint-angle perturbation
  seed: 1
  report_dir: reports/benchmarks # buckle_side.{md,json} go here (relative: to the repository root)
