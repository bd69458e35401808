# The paper's protocol: 84 training and 500 test grasp positions; 10 training
# and 100 test positions per throw direction. The paper gives no CMA-ES
# budgets; ours are stated here.
defaults:
  - /schema/profile@_here_  # the keys and types (spirob_olr.schema)
  - _self_

name: paper
settings: [grasp, throw135, throw45, throw90]
grasp:
  n_train: 84
  n_test: 500
  train_seed: 1
  test_seed: 2
  expert_budget: 2000
  refine_budget: 2000
throw:                         # per direction setting
  n_train: 10
  n_test: 100
  train_seed: 3
  test_seed: 4
  expert_budget: 3000
  refine_budget: 3000
expert_stop_on_success: false  # experts keep the best solution within the budget (the paper)
baselines:                     # Table II: every method on every setting's whole test set
  methods: [de, spsa, turbo, nelder_mead, ws_cmaes, nearest_cmaes]
  settings: [grasp, throw135, throw45, throw90]
  n_test: 500                  # capped by each setting's test-set size (100 per throw direction)
ablations:                     # Table III (grasp, 500 conditions)
  names: [nearest_start, nearest_mirror_start, no_wrap, no_gap, no_nn]
  n_test: 500
  cost_start: mlp               # no_wrap / no_gap refine from the paper's NN start (its ablations did)
