# @package _global_
# benchmarks/release_speeds.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  switch_times_s: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]   # t1: the left cable fully in until then, then released or reversed
  objects: [[-0.05, 0.10], [-0.05, 0.20], [-0.10, 0.10], [-0.10, 0.20], [-0.15, 0.15], [-0.08, 0.30]]  # starts beside the body (m)
  records: results/refine_eval     # the refined throws' records: <records>/<setting>/<refiner>/*.json
  refiner: cmaes
  report_dir: reports/benchmarks   # release_speeds.{md,json} go here (relative: to the repository root)
