# @package _global_
# benchmarks/record_size.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  estimate: paper                  # the profile whose size is estimated from the committed (default) one
  limit_mb: 50.0                   # the budget for committed records (issue 21)
  report_dir: reports/benchmarks   # record_size.{md,json} go here (relative: to the repository root)
