"""The UR5 and the Panda at a posture away from their singularities."""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc

#: Bent elbows, wrists away from alignment [rad].
POSTURES = {
    "ur5": np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0]),
    "panda": np.array([0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.785, 0.0]),
}
FRAMES = {"ur5": "tool0", "panda": "panda_hand_tcp"}


@pytest.fixture(scope="session")
def ur5():
    return ftc.load_robot("ur5")


@pytest.fixture(scope="session")
def panda():
    return ftc.load_robot("panda")
