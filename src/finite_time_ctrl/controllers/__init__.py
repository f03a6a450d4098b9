"""The controllers of [SuZheng2011]_ and the contract they share.

FIDC and the three it is compared with (IDC, CTSM, CFPD+), and, beyond
the paper, PID (a stateful computed-torque law) and the sampled-data
SampledFIDC and ImplicitCTSM (laws that know their torque is held).
Every class that declares a ``cli_name`` is in
:mod:`~finite_time_ctrl.controllers.registry`. Real
conditions wrap any of them (:class:`ControllerWrapper`): sensing
(:class:`NoisySensors`), delay (:class:`TorqueDelay`,
:class:`MeasurementDelay`), a torque-rate limit (:class:`TorqueRateLimit`),
time-varying torque disturbances (:class:`TorqueDisturbance`), and damping
compensated for the held torque (:class:`SampledDampingCompensation`).
"""

from ._wrapper import ControllerWrapper
from .base import Controller, InverseDynamicsController
from .cfpd_plus import CFPDPlus
from .ctsm import CTSM
from .delayed import TorqueDelay
from .disturbance import TorqueDisturbance
from .fidc import FIDC
from .idc import IDC
from .implicit_ctsm import ImplicitCTSM
from .measurement_delay import MeasurementDelay
from .pid import PID
from .rate_limited import TorqueRateLimit
from .registry import controller_class, registered
from .sampled_damping import SampledDampingCompensation
from .sampled_fidc import SampledFIDC
from .sensing import NoisySensors

__all__ = [
    "CFPDPlus",
    "CTSM",
    "Controller",
    "ControllerWrapper",
    "FIDC",
    "IDC",
    "ImplicitCTSM",
    "InverseDynamicsController",
    "MeasurementDelay",
    "NoisySensors",
    "PID",
    "SampledDampingCompensation",
    "SampledFIDC",
    "TorqueDelay",
    "TorqueDisturbance",
    "TorqueRateLimit",
    "controller_class",
    "registered",
]
