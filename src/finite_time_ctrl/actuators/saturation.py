"""Effort saturation: the torque clipped to the joints' limits."""

from __future__ import annotations

import numpy as np

from .._checks import positive_per_joint
from .base import Actuator


class Saturation(Actuator):
    r"""Clip the torque to :math:`[-\tau_{max}, \tau_{max}]` per joint.

    :math:`\tau_{max}` defaults to the robot's URDF effort limits; joints
    whose limit is 0, unset or infinite are not clipped (URDF exporters
    write ``effort="0"`` for "no limit given", and a zero limit would hold
    the joint at zero torque). The loop records which samples were clipped
    (``Rollout.saturated``).

    Args:
        robot: The robot.
        limit: :math:`\tau_{max}` per joint [N m or N], > 0 (``inf``: not
            clipped), a number or one per joint; None: the effort limits.

    Raises:
        SettingError: If a limit is not > 0 or of the wrong size.
    """

    cli_name = "saturation"
    #: Its C++ twin in the engine (src/engine/actuators.cpp).
    engine_name = "saturation"
    parameter_names = ("limit",)

    def __init__(self, robot, limit=None):
        """Check the limit (see the class docstring)."""
        super().__init__(robot)
        if limit is None:
            lim = np.asarray(robot.effort_limit, dtype=float)
            lim = np.where(np.isfinite(lim) & (lim > 0), lim, np.inf)
            lim.flags.writeable = False
        else:
            lim = positive_per_joint(
                limit, robot.nv, "limit", "Saturation", "[N m]"
            )
        self.limit = lim

    def clipped(self, tau):
        """Return which entries of ``tau`` (N, nv) the stage clips."""
        return np.abs(tau) > self.limit

    def apply(self, tau, state, *, t, dt):
        """Return the clipped torque."""
        return np.minimum(np.maximum(tau, -self.limit), self.limit), state
