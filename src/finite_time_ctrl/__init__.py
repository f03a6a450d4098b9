"""finite_time_ctrl: finite-time trajectory tracking of robot manipulators.

Model-based tracking controllers on Pinocchio's dynamics of any URDF: the
finite-time inverse dynamics controller (FIDC) of [SuZheng2011]_ and the
three controllers it is compared with.

The names below are imported on first use (PEP 562 ``__getattr__``, as
SciPy's subpackages are): ``import finite_time_ctrl`` costs nothing until
a name is read, so the ``ftc`` command handles Ctrl-C from its first
instruction instead of after Pinocchio's and NumPy's imports.
"""

from __future__ import annotations

import importlib
import sys
import types

from ._version import __version__

#: ``typing.TYPE_CHECKING`` without importing typing (mypy reads the name).
TYPE_CHECKING = False

#: Each public name and the module it comes from (``None``: the name is a
#: submodule of this package).
_EXPORTS = {
    "CFPDPlus": ".controllers",
    "CTSM": ".controllers",
    "Controller": ".controllers",
    "ControlLoop": ".control_loop",
    "FIDC": ".controllers",
    "IDC": ".controllers",
    "ImplicitCTSM": ".controllers",
    "InverseDynamicsController": ".controllers",
    "OutputFeedbackFIDC": ".controllers",
    "PID": ".controllers",
    "SampledFIDC": ".controllers",
    "FiniteTimeCtrlError": ".exceptions",
    "GainError": ".exceptions",
    "LimitWarning": ".exceptions",
    "ModelError": ".exceptions",
    "ModelWarning": ".exceptions",
    "PluginError": ".exceptions",
    "RobotNotFoundError": ".exceptions",
    "RolloutFileError": ".exceptions",
    "SettingError": ".exceptions",
    "ShapeError": ".exceptions",
    "SimulationError": ".exceptions",
    "TrajectoryError": ".exceptions",
    "ViewerError": ".exceptions",
    "Pipeline": ".pipeline",
    "PinocchioPlant": ".plants",
    "Plant": ".plants",
    "Robot": ".robot",
    "Rollout": ".rollout",
    "check_limits": ".limits",
    "compare": ".comparison",
    "known_robots": ".robot_names",
    "load_robot": ".loading",
    "sig": "._sig",
    "simulate": ".simulate",
    "simulate_batch": ".simulate",
    "actuators": None,
    "design": None,
    "disturbances": None,
    "estimators": None,
    "integrators": None,
    "metrics": None,
    "plants": None,
    "registry": None,
    "sensors": None,
    "trajectories": None,
}

__all__ = [
    "CFPDPlus",
    "CTSM",
    "ControlLoop",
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


class _Package(types.ModuleType):
    """The package module, keeping its public names over its submodules.

    Importing a submodule binds it on its package: importing
    ``finite_time_ctrl.simulate`` (the module) would hide ``simulate``
    (the function) until then eagerly re-bound by ``from .simulate import
    simulate``. Here such a binding is dropped, and ``__getattr__``
    resolves the name as the public one, as the eager import did.
    """

    def __setattr__(self, name, value):
        """Bind ``name``, unless it is a submodule hiding a public name."""
        if _EXPORTS.get(name) is not None and isinstance(
            value, types.ModuleType
        ):
            return
        super().__setattr__(name, value)

    def __reduce__(self):
        """Pickle the package by name, as pickle does a plain module.

        cloudpickle, which ships a function of a user's script to study
        workers with the globals it reads (``ftc``), knows modules by their
        exact type, not a subclass of it.
        """
        return importlib.import_module, (self.__name__,)


sys.modules[__name__].__class__ = _Package


def __getattr__(name: str):
    """Import a public name on first use and keep it."""
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    source = _EXPORTS[name]
    if source is None:
        value = importlib.import_module(f".{name}", __name__)
    else:
        value = getattr(importlib.import_module(source, __name__), name)
    globals()[name] = value
    return value


def __dir__():
    """List the public names with the module's own."""
    return sorted({*globals(), *_EXPORTS})


if TYPE_CHECKING:  # what static tools see: the eager imports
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
    from .comparison import compare
    from .control_loop import ControlLoop
    from .controllers import (
        CTSM,
        FIDC,
        IDC,
        PID,
        CFPDPlus,
        Controller,
        ImplicitCTSM,
        InverseDynamicsController,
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
