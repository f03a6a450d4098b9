"""A late sensor: the controller sees the state of d periods ago."""

from __future__ import annotations

from .._checks import integer_at_least_one
from .._delay_line import delayed
from .base import Measurement, Sensor


class MeasurementDelay(Sensor):
    r"""The measurement reaches the controller d control periods late.

    At :math:`t_k` the output is the input of :math:`t_{\max(k-d, 0)}`:
    over the first d periods the first one is held. The reference the law
    pairs it with is the current one (the controller knows the time).
    Compare :class:`~finite_time_ctrl.actuators.TorqueDelay`, which delays
    the torque instead. The state keeps the last d measurements.

    Args:
        robot: The robot.
        periods: The delay d, an integer >= 1 [control periods].

    Raises:
        SettingError: If ``periods`` is not an integer >= 1.
    """

    cli_name = "measurement_delay"
    #: Its C++ twin in the engine (src/engine/sensors.cpp).
    engine_name = "measurement_delay"
    parameter_names = ("periods",)

    def __init__(self, robot, periods):
        """Check the delay (see the class docstring)."""
        super().__init__(robot)
        self.periods = integer_at_least_one(
            periods, "periods", "MeasurementDelay"
        )

    def init_state(self, n):
        """Return no measurement kept yet."""
        return ()

    def measure(self, q, v, state, *, t, dt):
        """Return the oldest kept measurement (this one at first)."""
        return delayed(Measurement(q, v), state, self.periods)
