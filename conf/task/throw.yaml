# Pick-and-throw: J_throw; success = direction error < 5 deg and speed >= v_min.
name: throw
direction_deg: 90.0   # measured in the x-z plane from +x: 90 = straight ahead (+z)
v_min_mps: 0.24
