# @package _global_
# benchmarks/solve_rate.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  grasps: 10                       # grasp positions
  throws: 5                        # positions per throw setting
  grasp_budget: 1500               # rollouts per grasp
  throw_budget: 3000               # rollouts per throw
  seed: 2024                       # seed of the sampled positions (the report is solve_rate_seed<seed>)
  name: null                       # the report's name (null: solve_rate_seed<seed>)
  out: null                        # a path: also write the per-condition results there as JSON
  report_dir: reports/benchmarks   # <name>.{md,json} go here (relative: to the repository root)
