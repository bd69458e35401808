# The whole pipeline in a few minutes on 2 cores (CI runs it). Tiny: proves
# the plumbing, not the science. One throw setting. No grasp expert verifies (the measured SpiRob cages the
# object, docs/decisions.md); one of the two throw experts does (the second, after 481 rollouts), so the
# warm-start model has a verified expert to train on.
defaults:
  - /schema/profile@_here_  # the keys and types (spirob_olr.schema)
  - _self_

name: smoke
settings: [grasp, throw90]
grasp:
  n_train: 4
  n_test: 4
  train_seed: 1
  test_seed: 2
  expert_budget: 256           # CMA-ES rollouts per training condition (neutral start); none succeeds
  refine_budget: 256           # rollouts per test condition (NN warm start included)
throw:
  n_train: 2
  n_test: 2
  train_seed: 6
  test_seed: 4
  expert_budget: 600
  refine_budget: 160
expert_stop_on_success: true
baselines:
  methods: [de, nearest_cmaes]
  settings: [throw90]
  n_test: 1
ablations:
  names: [no_nn]
  n_test: 1
  cost_start: mlp               # no_wrap / no_gap refine from the paper's NN start (its ablations did)
