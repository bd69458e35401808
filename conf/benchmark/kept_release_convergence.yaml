# @package _global_
# benchmarks/kept_release_convergence.py, a Hydra app: the pipeline's config (conf/config.yaml) plus its own options.
defaults:
  - /config
  - common
  - _self_

benchmark:
  x_m: 0.140                  # object start x (m)
  z_m: 0.135                  # object start z (m)
  direction_deg: 135.0        # desired release direction (deg from +x)
  v_min_mps: 0.18             # minimum release speed (m/s)
  timesteps_s: [0.002, 0.001] # search timesteps (s), one search each
  budget: 3000                # rollouts per search
  samples: 48                 # candidates drawn around the kept p
  sigma: 0.05                 # standard deviation of the candidates per unit-box coordinate (-)
  seed: 0                     # seed of the candidates
