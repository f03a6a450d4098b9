"""An actuator whose torque cannot change faster than a rate limit."""

from __future__ import annotations

import numpy as np

from .._checks import positive_per_joint
from .base import Actuator


class TorqueRateLimit(Actuator):
    r"""Limit the change of torque per period to :math:`r\,T`.

    :math:`|\tau_k - \tau_{k-1}| \le r\,T`: the incoming torque is clipped
    to within :math:`r T` of the torque this stage put out at the previous
    instant (none at k = 0), T the period the loop runs at. The state keeps
    that torque.

    Args:
        robot: The robot.
        rate: The limit r per joint, > 0 [N m / s], a number or one per
            joint (``inf``: no limit).

    Raises:
        SettingError: If ``rate`` is not > 0 or of the wrong size.
    """

    cli_name = "torque_rate_limit"
    #: Its C++ twin in the engine (src/engine/actuators.cpp).
    engine_name = "torque_rate_limit"
    parameter_names = ("rate",)

    def __init__(self, robot, rate):
        """Check the limit (see the class docstring)."""
        super().__init__(robot)
        self.rate = positive_per_joint(
            rate, robot.nv, "rate", "TorqueRateLimit", "[N m / s]"
        )

    def init_state(self, n):
        """Return no torque put out yet."""
        return None

    def apply(self, tau, state, *, t, dt):
        """Return the torque clipped to the rate limit."""
        if state is not None:
            step = self.rate * dt
            tau = np.clip(tau, state - step, state + step)
        return tau, tau
