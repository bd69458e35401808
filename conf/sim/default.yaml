defaults:
  - /schema/sim@_here_  # the keys and types (spirob_olr.schema)
  - _self_

timestep_s: 0.002           # benchmarks/timestep_sensitivity.py on the servo model; 1 ms meets more of its criteria at 1.9x the cost (docs/decisions.md, "Timestep with the spool servos")
integrator: implicitfast
solver: Newton
cone: elliptic
impratio: 10.0
iterations: 50
slack_fraction: 0.5
contact_timeconst_s: 0.01   # soft contact time constant: 5 steps at 2 ms
limit_timeconst_s: 0.004    # 2 steps at 2 ms (MuJoCo's floor), for the joint limits and the cables' inextensibility
