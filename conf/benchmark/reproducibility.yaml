# @package _global_
# benchmarks/reproducibility.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  per_setting: 6                   # refinement records re-run per setting (seeded, stratified by verdict; more: all)
  experts: 0                       # expert records re-run per setting (the same sample; 0: none)
  seed: 0                          # seed of the sample
  settings: []                     # settings re-run ([]: every setting of profile.settings)
  results: results/refine_eval     # the records <results>/<setting>/cmaes/*.json (relative: to the repository root)
  experts_dir: data/experts        # the expert records <experts_dir>/<setting>/*.json
  rerun_dir: outputs/benchmarks/reproducibility/records  # the re-runs, one JSON each (resumable; git-ignored)
  report_dir: reports/benchmarks   # reproducibility.{md,json} go here (relative: to the repository root)
