# The 24-parameter search box (our choice; the paper gives none) and g(t)'s
# phase transition width (normalized time).
phase_width: 0.04
bounds:
  b0: [0.0, 1.0]
  beta: [-4.0, 4.0]
  s0: [-1.0, 1.0]
  gamma: [-4.0, 4.0]
  kappa: [0.0, 2.0]
  epsilon: [-0.5, 0.5]
  k_w: [1.0, 20.0]
  c_w: [0.1, 0.9]
  rho: [-2.0, 2.0]
  a: [-1.0, 1.0]
