"""Disturbance stages: torques the plant feels beside the applied one.

A sequence of disturbances is a :class:`DisturbanceSum`. A disturbance of
another package registers through the entry-point group
``finite_time_ctrl.disturbances`` (:mod:`finite_time_ctrl.registry`).
"""

from .base import Disturbance
from .disturbance_sum import DisturbanceSum
from .torque_disturbance import KINDS, TorqueDisturbance

__all__ = ["KINDS", "Disturbance", "DisturbanceSum", "TorqueDisturbance"]
