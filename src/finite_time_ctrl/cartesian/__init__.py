"""Cartesian targets: a frame's pose or timed path of poses.

A :class:`PosePath` (a :class:`Circle`, :class:`PoseSamples` read from a
CSV or ``.npz`` file, or a pose held) says where a frame should be;
:func:`joint_reference` turns it into a joint reference by differential
IK (pink), within the joints' position and velocity limits, with a
posture task for a redundant arm. Any joint-space law tracks that
reference, and :class:`~finite_time_ctrl.controllers.TaskSpaceFIDC`
tracks the frame's pose itself. :func:`frame_errors` measures a rollout
against the path; near a singularity the IK and the task-space law stop
with a :class:`SingularityReport`.
"""

from .circle import Circle
from .errors import FrameErrors, frame_errors
from .figures import cartesian_figures, error_figure, path_figure
from .ik import IKResult, joint_reference
from .kinematics import AXES, poses
from .pose_path import PosePath, Poses
from .pose_samples import PoseSamples
from .singularity import (
    MIN_MANIPULABILITY,
    SingularityReport,
    singularity_report,
)

__all__ = [
    "AXES",
    "Circle",
    "FrameErrors",
    "IKResult",
    "MIN_MANIPULABILITY",
    "PosePath",
    "PoseSamples",
    "Poses",
    "SingularityReport",
    "cartesian_figures",
    "error_figure",
    "frame_errors",
    "joint_reference",
    "path_figure",
    "poses",
    "singularity_report",
]
