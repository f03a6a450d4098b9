"""Continuous terminal sliding mode control (CTSM), Eq. (18)."""

from __future__ import annotations

from .._sig import sig
from ..gains import diagonal_gain, exponent_in
from .base import InverseDynamicsController

_WHERE = "Eq. (18) of [SuZheng2011]"


class CTSM(InverseDynamicsController):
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
    gain_names = ("beta", "gamma", "k1", "k2", "r")
    cli_name = "ctsm"
    #: Its C++ twin in the engine (src/engine/laws.cpp).
    engine_name = "ctsm"
    default_gains = {
        "beta": 0.5,
        "gamma": 1.5,
        "k1": 25.0,
        "k2": 20.0,
        "r": 0.2,
    }
    gain_help = "beta=0.5 gamma=1.5 k1=25 k2=20 r=0.2"
    gain_units = {"beta": "s^gamma", "gamma": "-", "r": "-"}

    def __init__(self, robot, *, beta, gamma, k1, k2, r):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot)
        nv = robot.nv
        self.beta = diagonal_gain(beta, nv, "beta", _WHERE)
        self.gamma = exponent_in(gamma, 1.0, 2.0, "gamma", _WHERE, nv=nv)
        self.k1 = diagonal_gain(k1, nv, "k1", _WHERE)
        self.k2 = diagonal_gain(k2, nv, "k2", _WHERE)
        self.r = exponent_in(r, 0.0, 1.0, "r", _WHERE)

    def sliding_variable(self, e, de):
        r"""Return :math:`s = e + \beta\,\mathrm{Sig}(\dot e)^\gamma`.

        Args:
            e: Position error, shape (..., nv).
            de: Velocity error, shape (..., nv).
        """
        return e + self.beta * sig(de, self.gamma)

    def acceleration(self, e, de, a_d):
        r"""Return the commanded acceleration of Eq. (18), (..., nv).

        .. math:: \ddot q_d - \beta^{-1}\gamma^{-1}
                  \mathrm{Sig}(\dot e)^{2-\gamma} - k_1 s
                  - k_2 \mathrm{Sig}(s)^r
        """
        s = self.sliding_variable(e, de)
        return a_d - (
            sig(de, 2.0 - self.gamma) / (self.beta * self.gamma)
            + self.k1 * s
            + self.k2 * sig(s, self.r)
        )
