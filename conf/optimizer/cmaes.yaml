# CMA-ES in unit-box coordinates of the parameter box (C0 = I there).
defaults:
  - /schema/optimizer@_here_  # the keys and types (spirob_olr.schema)
  - _self_

name: cmaes
sigma0: 0.2
popsize: 16
stall_generations: 15  # restart after 15 generations without progress
restart_kick: 0.0      # 0 = restart from the start point; > 0 = from the best so far + N(0, kick^2) (unit box)
restart_popsize_factor: 2.0  # population x this factor at each restart (2 = IPOP-CMA-ES; 1 = constant population)
budget: 1500          # rollouts per condition, the start point included
stop_on_success: true
