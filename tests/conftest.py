"""Fixtures shared by several test modules."""

import shutil

import pytest

from spirob_olr.robot import SceneSpec
from spirob_olr.sim import RolloutEngine


@pytest.fixture(scope="module")
def engine():
    """The rollout engine of the default scene (2 threads), one per test module."""
    return RolloutEngine(SceneSpec(), nthread=2)


@pytest.fixture(scope="session")
def _empty_mlflow_store(tmp_path_factory):
    """A SQLite MLflow store with its tables created, once per session: creating them takes 3-7 s."""
    from mlflow import MlflowClient

    path = tmp_path_factory.mktemp("mlflow_template") / "mlflow.db"
    MlflowClient(f"sqlite:///{path}").search_experiments()
    return path


@pytest.fixture
def mlflow_store(tmp_path, _empty_mlflow_store):
    """``tmp_path/mlflow.db``: a test's own empty MLflow store (a copy of the session's, tables created)."""
    path = tmp_path / "mlflow.db"
    shutil.copy(_empty_mlflow_store, path)
    return path
