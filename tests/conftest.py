"""Shared fixtures; NumPy floating-point warnings raise in every test."""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc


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
