"""Inverse dynamics (computed torque) control, Eq. (17) of [SuZheng2011]_."""

from __future__ import annotations

from ..gains import diagonal_gain
from .base import InverseDynamicsController

_WHERE = "Eq. (17) of [SuZheng2011]"


class IDC(InverseDynamicsController):
    r"""Spong–Ortega inverse dynamics control, Eq. (17).

    .. math::
        \tau = M(q)\,[\ddot q_d - K_p e - K_d \dot e]
               + C(q, \dot q)\dot q + D\dot q + g(q)

    computed as one RNEA call. With an exact model the error obeys the
    linear :math:`\ddot e + K_d \dot e + K_p e = 0`: homogeneous of degree
    0 with weights (1, 1), exponentially but not finite-time stable.

    Args:
        robot: Nominal robot model.
        Kp: Proportional gain, positive diagonal: scalar, (nv,) or
            (nv, nv), [1/s^2].
        Kd: Derivative gain, positive diagonal, [1/s].

    Raises:
        GainError: If a gain is not positive diagonal of the robot's size.
    """

    homogeneity_degree = 0.0
    homogeneity_weights = (1.0, 1.0)
    finite_time = False
    gain_names = ("Kp", "Kd")
    cli_name = "idc"
    #: Its C++ twin in the engine (src/engine/laws.cpp).
    engine_name = "idc"
    default_gains = {"Kp": 50.0, "Kd": 25.0}
    gain_help = "Kp=50 Kd=25, acceleration units"
    gain_units = {"Kp": "1/s²", "Kd": "1/s"}

    def __init__(self, robot, *, Kp, Kd):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot)
        self.Kp = diagonal_gain(Kp, robot.nv, "Kp", _WHERE)
        self.Kd = diagonal_gain(Kd, robot.nv, "Kd", _WHERE)

    def acceleration(self, e, de, a_d):
        r"""Return :math:`\ddot q_d - K_p e - K_d \dot e`, Eq. (17)."""
        return a_d - self.Kp * e - self.Kd * de
