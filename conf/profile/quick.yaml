# The newcomer's default: small but meaningful (about 70 min on 2 cores at 2 ms; 2.5-3 h at the 1 ms default, estimated).
name: quick
settings: [grasp, throw135, throw45, throw90]
grasp:
  n_train: 24
  n_test: 40
  train_seed: 1
  test_seed: 2
  expert_budget: 1000
  refine_budget: 1000
throw:                         # per direction setting
  n_train: 5
  n_test: 10
  train_seed: 3
  test_seed: 4
  expert_budget: 1500
  refine_budget: 1500
expert_stop_on_success: false  # experts keep the best solution within the budget (the paper)
baselines:                     # Table II: other refiners, same NN start and budget (TuRBO-1 is slow per rollout)
  methods: [de, spsa, turbo, nelder_mead, ws_cmaes, nearest_cmaes]
  settings: [grasp]
  n_test: 5                    # the first 5 grasp test conditions
ablations:                     # Table III (grasp)
  names: [no_wrap, no_gap, no_nn]
  n_test: 8
