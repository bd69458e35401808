# MLflow store: SQLite file at the repository root (git-ignored), opened by an
# absolute URI at run time. Browse: mlflow ui --backend-store-uri sqlite:///$PWD/mlflow.db
store: mlflow.db
experiment: spirob-olr
