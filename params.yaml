robot:
  length_m: 0.46
  base_width_m: 0.084
  tip_width_m: 0.01
  delta_theta_deg: 30.0
  thickness_m: 0.015
  density_kg_m3: 1200.0
  hole_fraction_base: 0.9
  hole_fraction_tip: 0.5
  stroke_mm: 320.0
  tendon_kp_n_per_m: 2500.0
  tendon_kv_ns_per_m: 20.0
  tendon_max_force_n: 60.0
  stiffness_base_nm_per_rad: 0.5
  stiffness_exponent: 3.0
  damping_time_s: 0.5
  armature_tip_kgm2: 3.0e-05
  armature_exponent: 1.0
  joint_limit_fraction: 1.0
  n_body_samples: 20
object:
  radius_m: 0.015
  height_m: 0.03
  mass_kg: 0.02
  table_friction: 0.3
  contact_friction: 0.7
  linear_damping_ns_per_m: 0.01
sim:
  timestep_s: 0.002
  integrator: implicitfast
  solver: Newton
  cone: elliptic
  impratio: 10.0
  iterations: 50
  slack_fraction: 0.5
seed: 0
horizon_s: 3.5
parallel:
  nthread: 2
