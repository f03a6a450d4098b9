"""A late actuator: the torque applied d control periods late."""

from __future__ import annotations

from .._checks import integer_at_least_one
from .._delay_line import delayed
from .base import Actuator


class TorqueDelay(Actuator):
    r"""Apply at :math:`t_k` the torque that came in at :math:`t_{k-d}`.

    :math:`\tau_k = \tau^{in}_{\max(k - d, 0)}`: over the first d periods
    the first torque is held. The state keeps the last d torques. Compare
    :class:`~finite_time_ctrl.sensors.MeasurementDelay`, which delays the
    measurement instead (the two differ in which reference the law pairs
    with the late state).

    Args:
        robot: The robot.
        periods: The delay d, an integer >= 1 [control periods].

    Raises:
        SettingError: If ``periods`` is not an integer >= 1.
    """

    cli_name = "torque_delay"
    #: Its C++ twin in the engine (src/engine/actuators.cpp).
    engine_name = "torque_delay"
    parameter_names = ("periods",)

    def __init__(self, robot, periods):
        """Check the delay (see the class docstring)."""
        super().__init__(robot)
        self.periods = integer_at_least_one(periods, "periods", "TorqueDelay")

    def init_state(self, n):
        """Return no torque kept yet."""
        return ()

    def apply(self, tau, state, *, t, dt):
        """Return the oldest kept torque (this one at first)."""
        return delayed(tau, state, self.periods)
