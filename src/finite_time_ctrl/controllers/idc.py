"""Inverse dynamics (computed torque) control, Eq. (17) of [SuZheng2011]_."""

from __future__ import annotations

import numpy as np

from .. import _fast
from ._gains import diagonal_gain
from .base import Controller

_WHERE = "Eq. (17) of [SuZheng2011]"


class IDC(Controller):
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

    def __init__(self, robot, *, Kp, Kd):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot)
        self.Kp = diagonal_gain(Kp, robot.nv, "Kp", _WHERE)
        self.Kd = diagonal_gain(Kd, robot.nv, "Kd", _WHERE)
        self._a_cmd = np.empty(robot.nv)  # the compiled path's output

    def compute_torque(self, q, v, q_d, v_d, a_d):
        """Return Eq. (17) as ``rnea(q, v, a_cmd) + D v``, shape (nv,)."""
        kernels = _fast.kernels
        if kernels is not None and self._euclidean:
            try:
                a_cmd = self._a_cmd
                kernels.idc(q, q_d, v, v_d, a_d, self.Kp, self.Kd, a_cmd)
            except _fast.KERNEL_INPUT_ERRORS:
                a_cmd = self._feedback(q, v, q_d, v_d, a_d)
        else:
            a_cmd = self._feedback(q, v, q_d, v_d, a_d)
        return self._rnea_torque(q, v, a_cmd)

    def _feedback(self, q, v, q_d, v_d, a_d):
        """Return the commanded acceleration of Eq. (17) with NumPy."""
        e = self._position_error(q, q_d)
        return a_d - self.Kp * e - self.Kd * (v - v_d)

    def _gains(self):
        return {"Kp": self.Kp, "Kd": self.Kd}
