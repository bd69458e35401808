# joblib over task conditions on this machine. n_jobs workers x nthread
# MuJoCo threads each; on 2 cores one worker with 2 rollout threads keeps
# both busy (a population is one batched rollout).
defaults:
  - /schema/parallel@_here_  # the keys and types (spirob_olr.schema)
  - _self_

backend: loky
n_jobs: 1
nthread: 2
scheduler_address: null
