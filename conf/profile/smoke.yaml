# The whole pipeline in a few minutes on 2 cores (CI runs it). Tiny: proves
# the plumbing, not the science.
name: smoke
grasp:
  n_train: 4
  n_test: 4
  train_seed: 1
  test_seed: 2
expert_budget: 160           # CMA-ES rollouts per training condition (neutral start)
expert_stop_on_success: true
refine_budget: 160           # rollouts per test condition (NN warm start included)
