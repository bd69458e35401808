# joblib on a dask cluster: set scheduler_address (tcp://host:8786); null
# starts a LocalCluster with n_jobs workers (a test of the cluster path).
defaults:
  - /schema/parallel@_here_  # the keys and types (spirob_olr.schema)
  - _self_

backend: dask
n_jobs: 2
nthread: 1
scheduler_address: null
