"""Sensor stages: what the controller measures of the plant's state.

The loop's sensor is :class:`ExactSensor` unless another is given; a
sequence of sensors is a :class:`SensorChain`. All work on the
configuration manifold, so continuous joints need no special case. A
sensor of another package registers through the entry-point group
``finite_time_ctrl.sensors`` (:mod:`finite_time_ctrl.registry`).
"""

from .base import Measurement, Sensor
from .chain import SensorChain
from .encoders import Encoders
from .exact import ExactSensor
from .measurement_delay import MeasurementDelay
from .noise import Noise
from .offset import Offset
from .positions_only import PositionsOnly
from .quantization import Quantization
from .velocity_from_positions import VelocityFromPositions

__all__ = [
    "Encoders",
    "ExactSensor",
    "Measurement",
    "MeasurementDelay",
    "Noise",
    "Offset",
    "PositionsOnly",
    "Quantization",
    "Sensor",
    "SensorChain",
    "VelocityFromPositions",
]
