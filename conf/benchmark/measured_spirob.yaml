# @package _global_
# benchmarks/measured_spirob.py, a Hydra app: the pipeline's config (conf/config.yaml) on the measured robot
# (conf/robot/measured_spirob.yaml, always) plus its own options: the measured data and the test rig's settings.
defaults:
  - /config
  - common
  - override /robot: measured_spirob
  - _self_

benchmark:
  # The measured SpiRob (master's thesis repository arben24/spirob-mjlab-sysid): static load test, a mass hung at
  # lever lever_m from the joint, its force perpendicular to the straight body and fixed in the world (alpha = 90
  # deg), deflection (deg) -> mass (g); free-vibration ring-downs: omega_n (rad/s, null: not measured) and zeta.
  # Its joint j (1 = base, 13 = tip) is our hinge joint{j-1}.
  joints:
    - joint: 1
      lever_m: 0.077
      deflection_deg: [10.0, 15.0, 20.0, 25.0, 30.0]
      mass_g: [130.0, 161.0, 201.0, 210.0, 420.0]
      omega_n_rad_s: 87.7           # its J = 8.72e-5 kg m^2 (an estimate)
      zeta: 0.125                   # +- 0.005
    - joint: 8
      lever_m: 0.057
      deflection_deg: [5.0, 10.0, 20.0, 25.0, 27.0, 30.0]
      mass_g: [61.0, 86.0, 155.0, 197.0, 200.0, 218.0]
      omega_n_rad_s: null
      zeta: 0.133
    - joint: 11
      lever_m: 0.050
      deflection_deg: [5.0, 10.0, 15.0, 20.0, 25.0, 27.0, 30.0]
      mass_g: [85.0, 143.0, 178.0, 225.0, 240.0, 270.0, 380.0]
      omega_n_rad_s: 316.0
      zeta: 0.148                   # +- 0.045 (its summary file; its README says 0.129)
    - joint: 13
      lever_m: 0.047
      deflection_deg: [5.0, 10.0, 15.0, 20.0, 25.0, 27.0, 30.0]
      mass_g: [90.0, 143.0, 180.0, 227.0, 280.0, 291.0, 320.0]
      omega_n_rad_s: 81.0           # its J = 1.05e-4 kg m^2 (an estimate)
      zeta: 0.134                   # +- 0.006
  limit_deg: 30.0                   # the source's joint limit: points at it (faces touching) are left out
  static_target_deg: 2.0            # target: static RMS angle error per joint (deg)
  zeta_target: 0.02                 # target: |zeta_model - zeta_measured|
  timestep_s: 0.0005                # the tests' timestep (s); zeta is also reported at sim.timestep_s
  static_max_s: 30.0                # longest simulated time to reach rest under a load (s)
  rest_speed_deg_s: 0.01            # at rest: every robot joint slower than this (deg/s)
  ringdown_start_deg: 3.0           # the ring-down's release deflection, from rest
  ringdown_periods: 6.0             # ring-down length in undamped periods of the locked model
  report_dir: reports/benchmarks    # measured_spirob.{md,json} go here (relative: to the repository root)
