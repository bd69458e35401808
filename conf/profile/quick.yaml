# The newcomer's default: small but meaningful (tens of minutes on 2 cores).
name: quick
grasp:
  n_train: 24
  n_test: 40
  train_seed: 1
  test_seed: 2
expert_budget: 1000
expert_stop_on_success: false  # experts keep the best solution within the budget (the paper)
refine_budget: 1000
