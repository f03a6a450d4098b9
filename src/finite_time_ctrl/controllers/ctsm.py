"""Continuous terminal sliding mode control (CTSM), Eq. (18)."""

from __future__ import annotations

import numpy as np
from numpy import copysign, fabs, power

from .. import _fast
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
        # The compiled path (_fast.kernels.ctsm, see FIDC): |de| to the
        # powers gamma and 2 - gamma in one NumPy call, s and |s| in C,
        # |s|^r in a second NumPy call (sqrt in C for r = 0.5), the law in
        # C.
        self._work = np.empty(2 * nv)
        self._pow = np.empty(2 * nv)
        self._exponents = np.concatenate([self.gamma, self._two_minus_gamma])
        self._s = np.empty(nv)
        self._abs_s = np.empty(nv)
        self._pow_s = np.empty(nv)
        self._sqrt_r = int(self.r == 0.5)
        self._a_cmd = np.empty(nv)

    def sliding_variable(self, e, de):
        r"""Return :math:`s = e + \beta\,\mathrm{Sig}(\dot e)^\gamma`.

        Args:
            e: Position error, shape (nv,).
            de: Velocity error, shape (nv,).
        """
        return e + self.beta * sig(de, self.gamma)

    def compute_torque(self, q, v, q_d, v_d, a_d):
        """Return Eq. (18) as ``rnea(q, v, a_cmd) + D v``, shape (nv,)."""
        kernels = _fast.kernels
        if kernels is not None and self._euclidean:
            try:
                a_cmd = self._kernel_feedback(kernels, q, v, q_d, v_d, a_d)
            except _fast.KERNEL_INPUT_ERRORS:
                a_cmd = self._feedback(q, v, q_d, v_d, a_d)
        else:
            a_cmd = self._feedback(q, v, q_d, v_d, a_d)
        return self._rnea_torque(q, v, a_cmd)

    def _kernel_feedback(self, kernels, q, v, q_d, v_d, a_d):
        """Return the acceleration of ``_feedback`` with the C kernel."""
        a_cmd = self._a_cmd
        kernels.ctsm(
            power,
            q,
            q_d,
            v,
            v_d,
            a_d,
            self.beta,
            self._inv_beta_gamma,
            self.k1,
            self.k2,
            self._work,
            self._pow,
            self._s,
            self._abs_s,
            self._pow_s,
            a_cmd,
            self._exponents,
            self._r,
            self._sqrt_r,
        )
        return a_cmd

    def _feedback(self, q, v, q_d, v_d, a_d):
        """Return the commanded acceleration of Eq. (18) with NumPy."""
        # beta, k2, 1/(beta gamma) > 0: c Sig(x)^a = copysign(c |x|^a, x).
        e = self._position_error(q, q_d)
        de = v - v_d
        ade = fabs(de)
        s = e + copysign(self.beta * ade**self.gamma, de)
        return a_d - (
            copysign(self._inv_beta_gamma * ade**self._two_minus_gamma, de)
            + self.k1 * s
            + copysign(self.k2 * fabs(s) ** self._r, s)
        )

    def _gains(self):
        return {
            "beta": self.beta,
            "gamma": self.gamma,
            "k1": self.k1,
            "k2": self.k2,
            "r": self.r,
        }
