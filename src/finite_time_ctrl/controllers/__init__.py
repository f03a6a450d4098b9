"""The controllers of [SuZheng2011]_ and the contract they share.

FIDC and the three it is compared with (IDC, CTSM, CFPD+), and PID, a
stateful computed-torque law beyond the paper. Every class that declares a
``cli_name`` is in :mod:`~finite_time_ctrl.controllers.registry`.
"""

from .base import Controller, InverseDynamicsController
from .cfpd_plus import CFPDPlus
from .ctsm import CTSM
from .fidc import FIDC
from .idc import IDC
from .pid import PID
from .registry import controller_class, registered

__all__ = [
    "CFPDPlus",
    "CTSM",
    "Controller",
    "FIDC",
    "IDC",
    "InverseDynamicsController",
    "PID",
    "controller_class",
    "registered",
]
