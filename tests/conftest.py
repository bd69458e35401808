"""Fixtures shared by several test modules."""

import pytest

from spirob_olr.robot import SceneSpec
from spirob_olr.sim import RolloutEngine


@pytest.fixture(scope="module")
def engine():
    """The rollout engine of the default scene (2 threads), one per test module."""
    return RolloutEngine(SceneSpec(), nthread=2)
