# Differential evolution (scipy, one generation per batched rollout); the population is CMA-ES's.
_target_: spirob_olr.optim.baselines.refine_de
_partial_: true
popsize: ${optimizer.popsize}
