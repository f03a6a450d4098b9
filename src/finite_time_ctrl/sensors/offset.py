"""A calibration offset: every reading off by a constant angle."""

from __future__ import annotations

from .._checks import per_joint
from .base import Measurement, Sensor


class Offset(Sensor):
    r"""Joint positions read with a constant offset per joint.

    :math:`q_m = q \oplus \delta` (:meth:`~finite_time_ctrl.Robot.integrate`
    along the tangent vector :math:`\delta`): an encoder whose zero is not
    the joint's. Velocities pass unchanged.

    Args:
        robot: The robot.
        offset: :math:`\delta` per joint [rad or m], finite: a number or
            one per joint.

    Raises:
        SettingError: If ``offset`` is not finite or of the wrong size.
    """

    cli_name = "offset"
    #: Its C++ twin in the engine (src/engine/sensors.cpp).
    engine_name = "offset"
    parameter_names = ("offset",)

    def __init__(self, robot, offset):
        """Check the offset (see the class docstring)."""
        super().__init__(robot)
        self.offset = per_joint(offset, robot.nv, "offset", "Offset", "[rad]")

    def measure(self, q, v, state, *, t, dt):
        """Return the offset configuration and the velocity."""
        return Measurement(self.robot.integrate(q, self.offset), v), state
