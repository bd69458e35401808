# joblib over task conditions on this machine. n_jobs workers x nthread
# MuJoCo threads each; on 2 cores one worker with 2 rollout threads keeps
# both busy (a population is one batched rollout).
backend: loky
n_jobs: 1
nthread: 2
scheduler_address: null
