"""Shared fixtures; NumPy floating-point warnings raise in every test.

Hypothesis profiles (tests/property/): ``ci``, the default, is
derandomized (a fixed seed, the same examples on every run) with at most
50 examples per test and no example database; ``dev`` searches 20 times
longer with fresh random examples. Choose with ``HYPOTHESIS_PROFILE=dev
python -m pytest tests/property``.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import finite_time_ctrl as ftc

settings.register_profile(
    "ci",
    derandomize=True,
    max_examples=50,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "dev",
    max_examples=1000,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(autouse=True)
def _strict_numpy():
    """Make overflow, invalid operations and division by zero raise."""
    with np.errstate(all="raise"):
        yield


@pytest.fixture
def rng():
    """A seeded random generator, so every test is reproducible."""
    return np.random.default_rng(20110550)


@pytest.fixture
def paper_arm():
    """The paper's 2-DOF arm from the bundled URDF."""
    return ftc.load_robot("paper_2dof")
