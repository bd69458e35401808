# CMA-ES (m0 = x0, C0 = I; sigma0 = the common scale). Its settings are the optimizer group's: one source.
_target_: spirob_olr.optim.registry.cmaes_refiner
_partial_: true
popsize: ${optimizer.popsize}
stall_generations: ${optimizer.stall_generations}
restart_kick: ${optimizer.restart_kick}
restart_popsize_factor: ${optimizer.restart_popsize_factor}
