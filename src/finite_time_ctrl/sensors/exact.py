"""Exact sensing: the controller reads the plant's true state."""

from __future__ import annotations

from .base import Measurement, Sensor


class ExactSensor(Sensor):
    """The plant's configuration and velocity, exactly (the paper's case).

    The default sensor of a loop; the loop skips it.

    Args:
        robot: The robot.
    """

    cli_name = "exact"
    is_identity = True

    def measure(self, q, v, state, *, t, dt):
        """Return ``(q, v)`` unchanged."""
        return Measurement(q, v), state
