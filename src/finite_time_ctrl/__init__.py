"""finite_time_ctrl: finite-time trajectory tracking of robot manipulators.

Model-based tracking controllers on Pinocchio's dynamics of any URDF: the
finite-time inverse dynamics controller (FIDC) of [SuZheng2011]_ and the
three controllers it is compared with.
"""

from . import metrics, trajectories
from .controllers import CFPDPlus, Controller, CTSM, FIDC, IDC
from .exceptions import (
    FiniteTimeCtrlError,
    GainError,
    ModelError,
    RobotNotFoundError,
    ShapeError,
    SimulationError,
    TrajectoryError,
    ViewerError,
)
from .loading import load_robot
from .robot import Robot
from .rollout import Rollout
from .simulate import simulate
from ._sig import sig

__version__ = "0.1.0"

__all__ = [
    "CFPDPlus",
    "CTSM",
    "Controller",
    "FIDC",
    "FiniteTimeCtrlError",
    "GainError",
    "IDC",
    "ModelError",
    "Robot",
    "RobotNotFoundError",
    "Rollout",
    "ShapeError",
    "SimulationError",
    "TrajectoryError",
    "ViewerError",
    "load_robot",
    "metrics",
    "sig",
    "simulate",
    "trajectories",
]
