"""Exception hierarchy of finite_time_ctrl.

Every error a user can trigger derives from :class:`FiniteTimeCtrlError` and
from the builtin exception it refines, so ``except ValueError`` keeps working
for code that does not know this library.
"""

from __future__ import annotations


class FiniteTimeCtrlError(Exception):
    """Base class of every error raised by finite_time_ctrl."""


class GainError(FiniteTimeCtrlError, ValueError):
    """A controller gain is outside the set the theory allows."""


class ShapeError(FiniteTimeCtrlError, ValueError):
    """An array does not have the shape the robot or the call requires."""


class ModelError(FiniteTimeCtrlError, ValueError):
    """A robot description is malformed or physically invalid."""


class RobotNotFoundError(FiniteTimeCtrlError, LookupError):
    """A robot name or file could not be resolved."""


class TrajectoryError(FiniteTimeCtrlError, ValueError):
    """A trajectory is ill-defined or violates the robot's limits."""


class SettingError(FiniteTimeCtrlError, ValueError):
    """A setting (dt, t_final, substeps, a tolerance, fps...) is invalid."""


class RolloutFileError(FiniteTimeCtrlError, ValueError):
    """A file is not a rollout written by ``Rollout.save``."""


class PluginError(FiniteTimeCtrlError, ImportError):
    """A stage offered by another package does not load or clashes.

    The message names the plugin (its entry point and package).
    """


class SimulationError(FiniteTimeCtrlError, RuntimeError):
    """A rollout could not be completed.

    Attributes:
        rollout: The :class:`~finite_time_ctrl.Rollout` holding every sample
            computed before the failure, or ``None``.
    """

    def __init__(self, message: str, rollout=None):
        """Store the message and the partial rollout."""
        super().__init__(message)
        self.rollout = rollout


class CodegenError(FiniteTimeCtrlError, RuntimeError):
    """Compiled dynamics could not be generated, compiled or checked."""


class CodegenUnavailable(CodegenError):
    """This machine cannot build compiled dynamics (no compiler, headers)."""


class ViewerError(FiniteTimeCtrlError, OSError):
    """The viewer could not serve or draw (e.g. every port tried in use)."""


class OutputError(FiniteTimeCtrlError, OSError):
    """An output directory is in use by another run, or is not usable."""


class ClusterError(FiniteTimeCtrlError, ConnectionError):
    """A Dask cluster cannot be reached, or does not match this client."""


class MissingPackageError(FiniteTimeCtrlError, ImportError):
    """An optional package a feature needs is not installed.

    The message names the feature and the command that installs it.
    """


class ModelWarning(UserWarning):
    """A robot description failed a check that ``strict=False`` waived."""


class UnreadPhysicsWarning(ModelWarning):
    """A URDF says something about its physics that no parser reads.

    An ``<origin quat=...>``, an attribute or element of a joint or an
    ``<inertial>`` outside the URDF specification: the dynamics leave it
    out, and the warning names it.
    """


class TrajectoryWarning(UserWarning):
    """A run leaves the interval a recorded reference's samples cover."""


class ViewerWarning(UserWarning):
    """The viewer draws less than it was given (a mesh, failed samples)."""


class LimitWarning(UserWarning):
    """A reference leaves the robot's position or velocity limits."""


class EngineUnavailableWarning(RuntimeWarning):
    """The compiled engine cannot run here: rollouts use NumPy alone."""


class CompiledDynamicsWarning(RuntimeWarning):
    """``dynamics="codegen"`` cannot be had: generic Pinocchio runs."""


class SingularityError(FiniteTimeCtrlError, ValueError):
    """A frame's task Jacobian lost rank along a Cartesian target.

    Raised by the differential IK of :mod:`finite_time_ctrl.cartesian` and
    by :class:`~finite_time_ctrl.controllers.TaskSpaceFIDC` instead of a
    torque or a joint velocity that would blow up. The message gives the
    time, the manipulability and its threshold, the task direction that
    cannot be moved along and the joint whose motion changes the
    manipulability fastest.

    Attributes:
        report: The :class:`~finite_time_ctrl.cartesian.SingularityReport`.
    """

    def __init__(self, message: str, report=None):
        """Store the message and the report."""
        super().__init__(message)
        self.report = report


class IKError(FiniteTimeCtrlError, ValueError):
    """The differential IK cannot follow a Cartesian target.

    The target is out of reach, or a position or velocity limit stops the
    frame short of it; the message names the time, the residual and the
    joint at its limit.
    """


#: The warnings of this library: ``ftc`` prints each as one line,
#: ``ftc COMMAND: warning: ...``, without Python's file and source line.
WARNINGS = (
    ModelWarning,
    LimitWarning,
    TrajectoryWarning,
    ViewerWarning,
    EngineUnavailableWarning,
    CompiledDynamicsWarning,
)
