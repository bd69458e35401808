# @package _global_
# benchmarks/warmstart.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  n_grasp: 10                      # grasp test conditions (the first ones)
  n_throw: 3                       # test conditions per throw setting (the first ones)
  grasp_budget: 300                # rollouts per grasp refinement
  throw_budget: 300                # rollouts per throw refinement
  starts: [neutral, random, mlp, nearest, nearest_mirror, nearest_mirror_k]  # the warm starts compared
  candidates: 8                    # start candidates of the _k starts (CMA-ES's first batch; model.start_candidates)
  curve_sizes: [3, 6, 11, 22]      # grasp expert counts of the expert-count curve ([]: no curve)
  curve_n_test: 6                  # grasp test conditions of the curve
  curve_starts: [mlp, nearest]     # the starts of the curve (mlp, nearest, nearest_mirror)
  subset_seed: 0                   # seed of the nested expert subsets
  held_out_seed: null              # null: the committed test sets; a seed: a held-out test set it draws
  report_dir: reports/benchmarks   # warmstart.{md,json} go here (relative: to the repository root)
  name: null                       # the report's name (null: warmstart, or warmstart_held_out with a held-out seed)
