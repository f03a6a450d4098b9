"""finite_time_ctrl: finite-time trajectory tracking of robot manipulators.

Model-based tracking controllers on Pinocchio's dynamics of any URDF: the
finite-time inverse dynamics controller (FIDC) of [SuZheng2011]_ and the
three controllers it is compared with.
"""

from . import (
    actuators,
    design,
    disturbances,
    estimators,
    integrators,
    metrics,
    plants,
    registry,
    sensors,
    trajectories,
)
from ._sig import sig
from ._version import __version__
from .comparison import compare
from .controllers import (
    CTSM,
    FIDC,
    IDC,
    PID,
    CFPDPlus,
    Controller,
    ImplicitCTSM,
    InverseDynamicsController,
    OutputFeedbackFIDC,
    SampledFIDC,
)
from .exceptions import (
    FiniteTimeCtrlError,
    GainError,
    LimitWarning,
    ModelError,
    ModelWarning,
    PluginError,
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
from .pipeline import Pipeline
from .plants import PinocchioPlant, Plant
from .robot import Robot
from .robot_names import known_robots
from .rollout import Rollout
from .simulate import simulate, simulate_batch

__all__ = [
    "CFPDPlus",
    "CTSM",
    "Controller",
    "FIDC",
    "FiniteTimeCtrlError",
    "GainError",
    "IDC",
    "ImplicitCTSM",
    "InverseDynamicsController",
    "LimitWarning",
    "ModelError",
    "ModelWarning",
    "OutputFeedbackFIDC",
    "PID",
    "Pipeline",
    "PinocchioPlant",
    "PluginError",
    "Plant",
    "Robot",
    "RobotNotFoundError",
    "RolloutFileError",
    "Rollout",
    "SampledFIDC",
    "SettingError",
    "ShapeError",
    "SimulationError",
    "TrajectoryError",
    "ViewerError",
    "__version__",
    "actuators",
    "check_limits",
    "compare",
    "design",
    "disturbances",
    "estimators",
    "integrators",
    "known_robots",
    "load_robot",
    "metrics",
    "plants",
    "registry",
    "sensors",
    "sig",
    "simulate",
    "simulate_batch",
    "trajectories",
]
