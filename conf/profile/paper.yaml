# The paper's protocol: 84 training and 500 test grasp positions. The paper
# gives no CMA-ES budgets; ours are stated here.
name: paper
grasp:
  n_train: 84
  n_test: 500
  train_seed: 1
  test_seed: 2
expert_budget: 2000
expert_stop_on_success: false
refine_budget: 2000
