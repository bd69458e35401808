# WS-CMA-ES (Nomura et al. 2021, the cmaes package): mean, step and covariance from the best gamma fraction
# of earlier tasks' solutions (source_x, source_costs: given at run time, e.g. the experts).
_target_: spirob_olr.optim.registry.ws_cmaes_refiner
_partial_: true
popsize: ${optimizer.popsize}
gamma: 0.1
alpha: 0.1
