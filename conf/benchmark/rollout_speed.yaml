# @package _global_
# benchmarks/rollout_speed.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  batches: [16, 32]                # random p per batch: the CMA-ES population, and after an IPOP restart (baseline: the first)
  repeats: 5                       # interleaved repeats per row; medians and min-max ranges reported
  threads: 2                       # threads of the parallel-efficiency measurement (the target's 2 cores)
  job_budget: 300                  # rollouts at most of the job row's refinement job (CMA-ES, neutral start, stops at the first success)
  job_repeats: 3                   # interleaved repeats of the job row (each: the serial job, then the threaded one)
  report_dir: reports/benchmarks   # rollout_speed.{md,json} go here (relative: to the repository root)
