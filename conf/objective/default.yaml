# Outcome-cost weights, fixed across experiments (our values; the paper gives none).
defaults:
  - /schema/objective@_here_  # the keys and types (spirob_olr.schema)
  - _self_

w_wrap: 1.0            # 1/rad, tip sweep A_wrap
w_gap: 20.0            # 1/m, mean body-object distance A_gap
w_dir: 50.0            # release direction term A_dir (a 5 deg error costs 2.8; 0.19 with the paper's 1 - cos)
w_vel: 150.0           # s/m, release speed term A_vel (0.02 m/s short of v_min costs 3, about 5 deg of A_dir)
delta: 0.001           # m/s, A_dir regularizer
failure_penalty: 200.0  # no release, or a diverged rollout: above the cost of any release (J_enc(t_rel-) <= w_gap x 0.46 m = 9.2,
                        # w_dir A_dir <= 100, w_vel A_vel <= 150 x 0.32 = 48, x (1 + speed_margin)), so every release ranks above no release (README)
wrap_either_way: true  # |A_wrap| (mirror-symmetric); false = the paper's counter-clockwise sweep
speed_hinge: true       # A_vel = max(0, v_min - |v_rel|); false = the paper's v_min - |v_rel| (rewards speed without bound)
speed_margin: 0.1       # A_vel's reference is (1 + speed_margin) v_min; the success test still asks for v_min. With 0 the
                        # hinge parks releases at v_min, where the dt/4 re-check (speed -11 % to +2 %, quartiles) fails them
                        # (docs/decisions.md, 2026-12-16); 0 = the paper's reference
direction_angle: true   # A_dir = (2/pi) * release angle error; false = the paper's 1 - cos (flat near zero)
w_hold: 0.0             # J_throw hold term w_hold * (1 - hold fraction); 0 = the paper's J_throw
hold_window_s: 0.1      # s before release over which the hold fraction is measured
