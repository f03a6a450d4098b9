"""The control laws of [SuZheng2011]_ and the contract they share.

FIDC and the three it is compared with (IDC, CTSM, CFPD+), and, beyond
the paper, PID (a stateful computed-torque law), the sampled-data
SampledFIDC and ImplicitCTSM (laws that know their torque is held), and
SampledDampingCompensation (damping compensated for the held torque), and
OutputFeedbackFIDC (FIDC from measured positions alone, with its own
homogeneous observer), and TaskSpaceFIDC (FIDC on a frame's pose,
:mod:`finite_time_ctrl.cartesian`).
They are the law stage of the loop (:mod:`finite_time_ctrl.stage`); every
class that declares a ``cli_name`` is offered by name
(:mod:`finite_time_ctrl.registry`, kind ``"law"``). Real conditions are
the other stages: :mod:`~finite_time_ctrl.sensors`,
:mod:`~finite_time_ctrl.estimators`, :mod:`~finite_time_ctrl.actuators`,
:mod:`~finite_time_ctrl.disturbances`.
"""

from .base import Controller, InverseDynamicsController
from .cfpd_plus import CFPDPlus
from .ctsm import CTSM
from .fidc import FIDC
from .idc import IDC
from .implicit_ctsm import ImplicitCTSM
from .output_feedback_fidc import OutputFeedbackFIDC
from .pid import PID
from .sampled_damping import SampledDampingCompensation
from .sampled_fidc import SampledFIDC
from .task_space_fidc import TaskSpaceFIDC

__all__ = [
    "CFPDPlus",
    "CTSM",
    "Controller",
    "FIDC",
    "IDC",
    "ImplicitCTSM",
    "InverseDynamicsController",
    "OutputFeedbackFIDC",
    "PID",
    "SampledDampingCompensation",
    "SampledFIDC",
    "TaskSpaceFIDC",
]
