"""Actuator stages: what becomes of the law's torque on its way in.

The loop's torque reaches the plant as the law computed it unless
actuator stages are given (a sequence is an :class:`ActuatorChain`);
``saturate=True`` appends :class:`Saturation` to the effort limits. An
actuator of another package registers through the entry-point group
``finite_time_ctrl.actuators`` (:mod:`finite_time_ctrl.registry`).
"""

from .base import Actuator
from .chain import ActuatorChain
from .saturation import Saturation
from .torque_delay import TorqueDelay
from .torque_rate_limit import TorqueRateLimit

__all__ = [
    "Actuator",
    "ActuatorChain",
    "Saturation",
    "TorqueDelay",
    "TorqueRateLimit",
]
