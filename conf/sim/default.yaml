defaults:
  - /schema/sim@_here_  # the keys and types (spirob_olr.schema)
  - _self_

timestep_s: 0.002           # chosen with benchmarks/timestep_sensitivity.py on the motor model (docs/decisions.md, 2026-12-16)
integrator: implicitfast
solver: Newton
cone: elliptic
impratio: 10.0
iterations: 50
slack_fraction: 0.5
contact_timeconst_s: 0.01   # soft contact time constant: 5 steps at 2 ms
limit_timeconst_s: 0.004    # 2 steps at 2 ms (MuJoCo's floor); joint limits stiffer: they must hold under 60 N of cable tension
