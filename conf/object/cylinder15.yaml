# The paper's object: a cylinder of radius 15 mm sliding on the table.
defaults:
  - /schema/object@_here_  # the keys and types (spirob_olr.schema)
  - _self_

radius_m: 0.015
height_m: 0.03
mass_kg: 0.02
table_friction: 0.3
contact_friction: 0.7
linear_damping_ns_per_m: 0.01
