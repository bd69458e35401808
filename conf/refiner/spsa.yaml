# SPSA with Spall's standard gain exponents (a_k ~ (k + 1)^-alpha, c_k = scale / (k + 1)^gamma).
_target_: spirob_olr.optim.baselines.refine_spsa
_partial_: true
alpha: 0.602
gamma: 0.101
