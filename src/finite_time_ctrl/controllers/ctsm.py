"""Continuous terminal sliding mode control (CTSM), Eq. (18)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy import copysign, fabs

from .._sig import sig
from ._gains import diagonal_gain, exponent_in
from .base import Controller

_WHERE = "Eq. (18) of [SuZheng2011]"


class CTSM(Controller):
    r"""Continuous terminal sliding mode control of Yu et al., Eq. (18).

    .. math::
        s = e + \beta\,\mathrm{Sig}(\dot e)^{\gamma}, \qquad
        \tau = M\ddot q_d + C\dot q + D\dot q + g
               - M\,[\beta^{-1}\gamma^{-1}\mathrm{Sig}(\dot e)^{2-\gamma}
               + k_1 s + k_2 \mathrm{Sig}(s)^r]

    computed as one RNEA call. The paper's text does not show where
    :math:`\beta^{-1}\gamma^{-1}` and the power :math:`2-\gamma` sit; this
    is the only placement for which
    :math:`\dot s = -\beta\gamma|\dot e|^{\gamma-1}(k_1 s + k_2
    \mathrm{Sig}(s)^r)` (see docs/paper.md). The error dynamics mixes the
    linear and the fractional power of ``s`` and is not homogeneous; it
    reaches ``s = 0`` and then ``e = 0`` in finite time.

    Args:
        robot: Nominal robot model.
        beta: Sliding-surface gain, positive diagonal [s^gamma].
        gamma: Sliding-surface power per joint, each in (1, 2).
        k1: Linear reaching gain, positive diagonal.
        k2: Power reaching gain, positive diagonal.
        r: Reaching power, ``0 < r < 1``.

    Raises:
        GainError: If a gain is not positive diagonal of the robot's size,
            a ``gamma`` entry is outside (1, 2) or ``r`` outside (0, 1).
    """

    finite_time = True

    def __init__(self, robot, *, beta, gamma, k1, k2, r):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot)
        nv = robot.nv
        self.beta = diagonal_gain(beta, nv, "beta", _WHERE)
        self.gamma = exponent_in(gamma, 1.0, 2.0, "gamma", _WHERE, nv=nv)
        self.k1 = diagonal_gain(k1, nv, "k1", _WHERE)
        self.k2 = diagonal_gain(k2, nv, "k2", _WHERE)
        self.r = exponent_in(r, 0.0, 1.0, "r", _WHERE)
        self._inv_beta_gamma = 1.0 / (self.beta * self.gamma)
        # 0-d exponent for the hot path (see FIDC); fixed at construction.
        self._r = np.array(self.r)
        self._two_minus_gamma = 2.0 - self.gamma

    def sliding_variable(self, e, de):
        r"""Return :math:`s = e + \beta\,\mathrm{Sig}(\dot e)^\gamma`.

        Args:
            e: Position error, shape (nv,).
            de: Velocity error, shape (nv,).
        """
        return e + self.beta * sig(de, self.gamma)

    def compute_torque(self, q, v, q_d, v_d, a_d):
        """Return Eq. (18) as ``rnea(q, v, a_cmd) + D v``, shape (nv,)."""
        # beta, k2, 1/(beta gamma) > 0: c Sig(x)^a = copysign(c |x|^a, x).
        if self._euclidean:
            e = q - q_d
        else:
            e = pin.difference(self._model, q_d, q)
        de = v - v_d
        ade = fabs(de)
        s = e + copysign(self.beta * ade**self.gamma, de)
        a_cmd = a_d - (
            copysign(self._inv_beta_gamma * ade**self._two_minus_gamma, de)
            + self.k1 * s
            + copysign(self.k2 * fabs(s) ** self._r, s)
        )
        tau = pin.rnea(self._model, self._data, q, v, a_cmd)
        if self.robot._has_damping:
            tau += self.robot.damping * v
        return tau

    def _gains(self):
        return {
            "beta": self.beta,
            "gamma": self.gamma,
            "k1": self.k1,
            "k2": self.k2,
            "r": self.r,
        }
