# @package _global_
# benchmarks/rollout_speed.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  batch: 16                        # random p per batch of rollouts
  repeats: 3                       # timings per measurement, the best one kept
  threads: 2                       # threads of the parallel-efficiency measurement (the target's 2 cores)
  report_dir: reports/benchmarks   # rollout_speed.{md,json} go here (relative: to the repository root)
