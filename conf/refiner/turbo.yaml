# TuRBO-1 (one trust region, GP with ARD lengthscales); the batch is CMA-ES's population.
_target_: spirob_olr.optim.turbo.refine_turbo
_partial_: true
popsize: ${optimizer.popsize}
n_candidates: null       # Thompson-sampling candidates per batch (null: min(100 d, 5000))
max_train: 256           # GP training points kept (nearest to the trust-region centre)
success_tolerance: 3     # successive improving batches before the region doubles
failure_tolerance: null  # successive failing batches before it halves (null: ceil(max(4, d) / popsize))
length_min: 0.0078125    # 0.5^7: restart when the region's side falls below this (unit box)
length_max: 1.6
