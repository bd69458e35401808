# The 24-parameter search box (our choice; the paper gives none) and g(t)'s
# phase transition width (normalized time).
defaults:
  - /schema/actuation@_here_  # the keys and types (spirob_olr.schema)
  - _self_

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
# The tendon motors as the paper's hardware has them: setpoints sent at 100 Hz and held (zero-order
# hold), each cable moving toward its setpoint at most 80 mm/s (the paper's rate limit). The optimizer
# therefore refines exactly what the motors execute, and exports need no temporal rescaling.
# rate_limit_mm_s: null is an ideal motor (u(t) at every physics step, the earlier model); exports
# are then stretched in time to the limit, the paper's protocol.
motor:
  command_rate_hz: 100.0
  rate_limit_mm_s: 80.0
