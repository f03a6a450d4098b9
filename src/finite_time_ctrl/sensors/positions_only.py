"""Positions only: no velocity reaches the controller."""

from __future__ import annotations

from .base import Measurement, Sensor


class PositionsOnly(Sensor):
    """Drop the measured velocity: the arm has no tachometers.

    Downstream, an estimator that needs no velocity (an observer) or a
    :class:`~finite_time_ctrl.sensors.VelocityFromPositions` stage must
    provide it.

    Args:
        robot: The robot.
    """

    cli_name = "positions_only"
    #: Its C++ twin in the engine (src/engine/sensors.cpp).
    engine_name = "positions_only"

    def measure(self, q, v, state, *, t, dt):
        """Return the positions, no velocity."""
        return Measurement(q, None), state

    def gives_velocity(self, given):
        """Never a velocity."""
        return False
