# The measured SpiRob (master's thesis repository arben24/spirob-mjlab-sysid): a TPU log-spiral SpiRob,
# 0.44 m centreline, 100 mm base, 30 mm tip, 30 deg units -> 14 units (its 14 segments), the first held in
# the mount -> 13 hinges (its joints 1..13, joint 1 at the base; its joint j is our joint{j-1}).
# benchmarks/measured_spirob.py (conf/benchmark/measured_spirob.yaml) checks this model against its data.
defaults:
  - /schema/robot@_here_  # the keys and types (spirob_olr.schema)
  - _self_

length_m: 0.44                    # the source's centreline length
base_width_m: 0.10                # the source's base diameter
tip_width_m: 0.03                 # the source's tip diameter
delta_theta_deg: 30.0             # the source's discretisation
thickness_m: 0.015                # the source gives none: the design tool's value (as conf/robot/spirob46.yaml)
density_kg_m3: 1210.0             # TPU, solid; the source printed its base joints with infill, so the real base is lighter
hole_fraction_base: 0.9           # as conf/robot/spirob46.yaml (the source gives no cable holes)
hole_fraction_tip: 0.5            # as conf/robot/spirob46.yaml
clamped_units: 1                  # the first segment sits in the mount: 13 free units, the source's 13 joints
stroke_mm: 320.0                  # as conf/robot/spirob46.yaml: cable pull-in at u = 1; half of it is slack at u = 0
# servo: as conf/robot/spirob46.yaml (docs/decisions.md, "Tendon servos"): stall force = the measured SpiRob's peak
# tendon force (about 110 N in its two-tendon recording); no-load speed = the paper's 80 mm/s; c = 110 N / 0.08 m/s
tendon_max_force_n: 110.0
servo_position_gain_n_per_m: 1.1e5  # the drive saturates 1 mm from its setpoint (a stiff position loop)
servo_reflected_mass_kg: 1.0        # rotor inertia reflected to the cable: an estimate, no datasheet value
# joints: static stiffness of the source's joints 1/8/11/13, each the least-squares fit (RMS angle error, torque
# m g r cos(theta)) of its static load test below the 30 deg limit, at its hinge's arc-length fraction of the free
# body (UnitGeometry.hinge_s of hinges 0/7/10/12); benchmarks/measured_spirob.py fits and checks them
stiffness_profile_s: [0.0, 0.672, 0.857, 0.956]
stiffness_profile_nm_per_rad: [0.404, 0.232, 0.285, 0.285]
damping_ratio: 0.13               # the source's ring-downs: 0.125-0.148 at joints 1/8/11/13
joint_limit_fraction: 1.0         # joint range +- delta_theta: the units' faces meet (the source's 30 deg limit)
channel_closure_margin_deg: 6.0      # the free cable would close 6 deg past the limit: a span closing at the limit kinks the path and rollouts chatter (numerical; docs/decisions.md)
n_body_samples: 20
