# The newcomer's default: small but meaningful (tens of minutes on 2 cores).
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
