# The newcomer's default: small but meaningful, sized to run in at most an hour on 2 cores
# (measured: README). Success rates on tens of conditions have wide intervals; the reports give
# each rate's Wilson 95 % interval. The paper's counts are in paper.yaml.
defaults:
  - /schema/profile@_here_  # the keys and types (spirob_olr.schema)
  - _self_

name: quick
settings: [grasp, throw135, throw45, throw90]
grasp:
  n_train: 48                  # the paper: 84; the nearest-expert start gains from denser experts
  n_test: 30
  train_seed: 1
  test_seed: 2
  expert_budget: 1000
  refine_budget: 1000
throw:                         # per direction setting
  n_train: 10                  # the paper's 10 per direction: at 5, one or two verified throws per direction
  n_test: 8
  train_seed: 3
  test_seed: 4
  expert_budget: 1500
  refine_budget: 1500
# experts stop at their first verified success: the warm start trains on verified solutions only,
# at a fraction of the cost (the paper keeps the best within the budget: paper.yaml)
expert_stop_on_success: true
baselines:                     # Table II: other refiners, same NN start and budget (TuRBO-1 is slow per rollout)
  methods: [de, spsa, turbo, nelder_mead, ws_cmaes, nearest_cmaes]
  settings: [grasp]
  n_test: 4                    # the first 4 grasp test conditions
ablations:                     # Table III (grasp)
  names: [nearest_start, nearest_mirror_start, no_wrap, no_gap, no_nn]
  n_test: 6
  cost_start: mlp               # no_wrap / no_gap refine from the paper's NN start (its ablations did)
