# Two-cable SpiRob from the public design tool's defaults (a ~ 4.95 mm,
# b ~ 0.17): 0.46 m long, 84 mm base, 10 mm tip, 30 deg units -> 24 units,
# with the joints, servos and cable guides of the measured SpiRob
# (../shared/REFERENCE.md section 4; conf/robot/measured_spirob.yaml is that robot). It can wrap the paper's
# 15 mm cylinder, but its 10 mm tip hinge with the measured stiffness rings at 3600 rad/s: it diverges at every
# timestep above about 0.3 ms (docs/decisions.md, "the default robot is the measured SpiRob").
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
clamped_units: 0
stroke_mm: 320.0                  # cable pull-in at u = 1; half of it is slack at u = 0 (our choice)
# servo (docs/decisions.md, "Tendon servos"): stall force = the measured SpiRob's peak tendon force (about
# 110 N in its two-tendon recording, a lower bound on what its servos pull); no-load speed = the paper's
# 80 mm/s (actuation.motor.rate_limit_mm_s); back-EMF damping c = 110 N / 0.08 m/s
tendon_max_force_n: 110.0
servo_position_gain_n_per_m: 1.1e5  # the drive saturates 1 mm from its setpoint (a stiff position loop)
servo_reflected_mass_kg: 1.0        # rotor inertia reflected to the cable: an estimate, no datasheet value
# joints: static stiffness of the measured SpiRob (least-squares fit of its static load test, joints 1/8/11/13,
# at their arc-length fraction of the free body; benchmarks/measured_spirob.py), interpolated along the body
stiffness_profile_s: [0.0, 0.672, 0.857, 0.956]
stiffness_profile_nm_per_rad: [0.404, 0.232, 0.285, 0.285]
damping_ratio: 0.13               # the measured SpiRob's ring-downs: 0.13 +- 0.01 at every joint
joint_limit_fraction: 1.0         # joint range +- delta_theta: the units' faces meet
channel_closure_margin_deg: 6.0      # the free cable would close 6 deg past the limit: a span closing at the limit kinks the path and rollouts chatter (numerical; docs/decisions.md)
n_body_samples: 20
