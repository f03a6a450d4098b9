"""finite_time_ctrl: finite-time trajectory tracking of robot manipulators.

Model-based tracking controllers on Pinocchio's dynamics of any URDF: the
finite-time inverse dynamics controller (FIDC) of [SuZheng2011]_ and the
three controllers it is compared with.
"""

from . import metrics, trajectories
from ._sig import sig
from .batch import simulate_batch
from .controllers import CTSM, FIDC, IDC, CFPDPlus, Controller
from .exceptions import (
    FiniteTimeCtrlError,
    GainError,
    LimitWarning,
    ModelError,
    ModelWarning,
    RobotNotFoundError,
    RolloutFileError,
    SettingError,
    ShapeError,
    SimulationError,
    TrajectoryError,
    ViewerError,
)
from .limits import check_limits
from .loading import load_robot
from .registry import known_robots
from .robot import Robot
from .rollout import Rollout
from .simulate import simulate

__version__ = "0.1.0"

__all__ = [
    "CFPDPlus",
    "CTSM",
    "Controller",
    "FIDC",
    "FiniteTimeCtrlError",
    "GainError",
    "IDC",
    "LimitWarning",
    "ModelError",
    "ModelWarning",
    "Robot",
    "RobotNotFoundError",
    "RolloutFileError",
    "SettingError",
    "Rollout",
    "ShapeError",
    "SimulationError",
    "TrajectoryError",
    "check_limits",
    "known_robots",
    "ViewerError",
    "load_robot",
    "metrics",
    "sig",
    "simulate",
    "simulate_batch",
    "trajectories",
]
