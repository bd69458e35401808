# @package _global_
# benchmarks/robustness.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  models: 8                        # seeded perturbed models
  seed: 0                          # seed of the perturbations
  results: results/refine_eval     # the records <results>/<setting>/cmaes/*.json (relative: to the repository root)
  report_dir: reports/benchmarks   # robustness.{md,json} go here (relative: to the repository root)
