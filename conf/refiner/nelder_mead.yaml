# Bounded adaptive Nelder-Mead (scipy); simplex x0 +- scale e_i; deterministic, no options.
_target_: spirob_olr.optim.baselines.refine_nelder_mead
_partial_: true
