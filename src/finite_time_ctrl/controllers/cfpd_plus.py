"""Continuous finite-time PD plus control (CFPD+), Eq. (19)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy import copysign, fabs

from ._gains import diagonal_gain, exponent_in
from .base import Controller

_WHERE = "Eq. (19) of [SuZheng2011]"


class CFPDPlus(Controller):
    r"""Su's continuous finite-time PD plus robot dynamics, Eq. (19).

    .. math::
        \tau = -K_p \mathrm{Sig}(e)^{a_1} - K_d \mathrm{Sig}(\dot e)^{a_2}
               + M(q)\ddot q_d + C(q, \dot q)\dot q_d + D\dot q_d + g(q)

    Note :math:`C(q, \dot q)\dot q_d`, not :math:`C\dot q`: this is one RNEA
    call at zero velocity, ``rnea(q, 0, a_d) = M a_d + g``, plus Pinocchio's
    Coriolis matrix times ``v_d``. The closed loop
    :math:`M\ddot e + C\dot e + K_p\mathrm{Sig}(e)^{a_1}
    + K_d\mathrm{Sig}(\dot e)^{a_2} = 0` depends on :math:`M(q)`: it is not
    decoupled and not homogeneous, and finite-time stable by Su's
    homogeneous-approximation argument.

    Args:
        robot: Nominal robot model.
        Kp: Proportional gain, positive diagonal [N m / rad^a1].
        Kd: Derivative gain, positive diagonal.
        a1: Position exponent, ``0 < a1 < 1``.
        a2: Velocity exponent; defaults to ``2 a1 / (1 + a1)`` as in
            Eq. (7); another value in (0, 1) is accepted.

    Raises:
        GainError: If a gain is not positive diagonal of the robot's size
            or an exponent is outside (0, 1).
    """

    finite_time = True

    def __init__(self, robot, *, Kp, Kd, a1, a2=None):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot)
        nv = robot.nv
        self.Kp = diagonal_gain(Kp, nv, "Kp", _WHERE)
        self.Kd = diagonal_gain(Kd, nv, "Kd", _WHERE)
        self.a1 = exponent_in(a1, 0.0, 1.0, "a1", _WHERE)
        if a2 is None:
            self.a2 = 2.0 * self.a1 / (1.0 + self.a1)
        else:
            self.a2 = exponent_in(a2, 0.0, 1.0, "a2", _WHERE)
        self._zero_v = np.zeros(nv)
        # 0-d exponents for the hot path (see FIDC); fixed at construction.
        self._a1, self._a2 = np.array(self.a1), np.array(self.a2)

    def compute_torque(self, q, v, q_d, v_d, a_d):
        """Return Eq. (19), shape (nv,)."""
        model, data = self._model, self._data
        e = self._position_error(q, q_d)
        de = v - v_d
        tau = pin.computeCoriolisMatrix(model, data, q, v) @ v_d
        tau += pin.rnea(model, data, q, self._zero_v, a_d)
        tau -= copysign(self.Kp * fabs(e) ** self._a1, e) + copysign(
            self.Kd * fabs(de) ** self._a2, de
        )
        if self.robot._has_damping:
            tau += self.robot.damping * v_d
        return tau

    def _gains(self):
        return {"Kp": self.Kp, "Kd": self.Kd, "a1": self.a1, "a2": self.a2}
