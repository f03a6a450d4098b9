"""Rollouts of the paper's arm for the viewer tests (short, so fast)."""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.trajectories import PaperTrajectory

GAINS = dict(Kp=np.diag([50.0, 40.0]), Kd=np.diag([25.0, 20.0]))


def paper_controllers(robot):
    """The four controllers of Section 5 with the paper's gains."""
    return {
        "FIDC": ftc.FIDC(robot, a1=0.5, **GAINS),
        "IDC": ftc.IDC(robot, **GAINS),
        "CTSM": ftc.CTSM(
            robot, beta=np.diag([0.5, 0.5]), gamma=np.diag([1.5, 1.5]),
            k1=np.diag([25.0, 25.0]), k2=np.diag([20.0, 20.0]), r=0.2,
        ),
        "CFPD+": ftc.CFPDPlus(robot, a1=0.5, **GAINS),
    }


def paper_rollout(robot, name="FIDC", t_final=1.0):
    """A rollout of the paper's setting, q(0) = (2, -1), dt = 1 ms."""
    return ftc.simulate(
        robot, paper_controllers(robot)[name], PaperTrajectory(),
        [2.0, -1.0], t_final=t_final, dt=1e-3,
    )


@pytest.fixture(scope="module")
def arm():
    return ftc.load_robot("paper_2dof")


@pytest.fixture(scope="module")
def fidc_rollout(arm):
    return paper_rollout(arm, "FIDC", 1.0)
