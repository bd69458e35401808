# Two-cable SpiRob from the public design tool's defaults (a ~ 4.95 mm,
# b ~ 0.17): 0.46 m long, 84 mm base, 10 mm tip, 30 deg units -> 24 units.
defaults:
  - /schema/robot@_here_  # the keys and types (spirob_olr.schema)
  - _self_

length_m: 0.46
base_width_m: 0.084
tip_width_m: 0.010
delta_theta_deg: 30.0
thickness_m: 0.015
density_kg_m3: 1200.0
hole_fraction_base: 0.9
hole_fraction_tip: 0.5
stroke_mm: 320.0                 # cable pull-in at u = 1; half of it is slack at u = 0
tendon_kp_n_per_m: 2500.0
tendon_kv_ns_per_m: 20.0
tendon_max_force_n: 60.0
stiffness_base_nm_per_rad: 0.5   # identified real SpiRob joints: 0.23-0.51 N m/rad
stiffness_exponent: 3.0          # k_i ~ width_i^3
damping_ratio: 1.0               # c_i = 2 zeta sqrt(k_i I_i); the real SpiRob's ~0.13 is not converged at 2 ms (docs/decisions.md, 2026-12-16)
armature_tip_kgm2: 3.0e-5
armature_exponent: 1.0
joint_limit_fraction: 1.0        # joint range +- delta_theta
n_body_samples: 20
