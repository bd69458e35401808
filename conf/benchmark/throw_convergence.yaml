# @package _global_
# benchmarks/throw_convergence.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  x_m: 0.2152                 # object start x (m)
  z_m: 0.1331                 # object start z (m)
  direction_deg: 135.0        # desired release direction (deg from +x)
  v_min_mps: 0.18             # minimum release speed (m/s)
  budget: 1500                # rollouts of the search
  keep: 40                    # re-run the last this many passing candidates
