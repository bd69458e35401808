# Success tests (see spirob_olr.success). Grasp: enclosure + retention pushes.
defaults:
  - /schema/success@_here_  # the keys and types (spirob_olr.schema)
  - _self_

near_distance_m: 0.045
min_coverage_deg: 240.0
min_units_in_contact: 3
push_force_n: 0.1              # 1.7 x the object's table friction
push_directions: 8
push_duration_s: 0.5
max_push_displacement_m: 0.015
max_direction_error_deg: 5.0   # throw: the paper's threshold
min_hold_fraction: 0.0         # throw: share of objective.hold_window_s before release in contact (0 = off, the paper's test)
verify_timestep_divisor: 4     # a success must also pass at timestep / 4 (1 = off)
verify_worst_cost: false     # true: a candidate failing that re-check is scored with the worse of its two costs
