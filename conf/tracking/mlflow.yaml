# MLflow store: SQLite file at the repository root (git-ignored), opened by an
# absolute URI at run time. Browse: mlflow ui --backend-store-uri sqlite:///$PWD/mlflow.db
defaults:
  - /schema/tracking@_here_  # the keys and types (spirob_olr.schema)
  - _self_

store: mlflow.db
experiment: spirob-olr
