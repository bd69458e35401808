# CMA-ES in unit-box coordinates of the parameter box (C0 = I there).
name: cmaes
sigma0: 0.2
popsize: 16
stall_generations: 15  # restart from the start point after 15 generations without progress
budget: 1500          # rollouts per condition, the start point included
stop_on_success: true
