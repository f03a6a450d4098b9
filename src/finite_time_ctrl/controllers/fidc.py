"""Finite-time inverse dynamics control (FIDC), Eq. (7) of [SuZheng2011]_."""

from __future__ import annotations

import warnings

import numpy as np

from .._sig import sig
from ..gains import signed_power_pd
from .base import InverseDynamicsController

_WHERE = "Eq. (7) of [SuZheng2011]"


class FIDC(InverseDynamicsController):
    r"""Finite-time inverse dynamics control, Eq. (7).

    .. math::
        \tau = M(q)\,[\ddot q_d - K_p \mathrm{Sig}(e)^{a_1}
               - K_d \mathrm{Sig}(\dot e)^{a_2}]
               + C(q, \dot q)\dot q + D\dot q + g(q)

    computed as one RNEA call, ``rnea(q, v, a_cmd) + D v``. With an exact
    model the error obeys the decoupled Eq. (9),
    :math:`\ddot e + K_p \mathrm{Sig}(e)^{a_1} + K_d \mathrm{Sig}(\dot
    e)^{a_2} = 0`, homogeneous of degree :math:`a_1 - 1 < 0` with weights
    (2, a1 + 1) for positions and velocities when
    :math:`a_2 = 2 a_1 / (1 + a_1)`, hence globally finite-time stable
    (Theorem 1).

    Args:
        robot: Nominal robot model.
        Kp: Proportional gain, positive diagonal: scalar, (nv,) or
            (nv, nv), [1/s^2 in units of rad^(1-a1)].
        Kd: Derivative gain, positive diagonal, same forms as ``Kp``.
        a1: Position exponent, ``0 < a1 < 1``.
        a2: Velocity exponent; defaults to ``2 a1 / (1 + a1)``. Any other
            value in (0, 1) is accepted with a warning: the error dynamics
            is then not homogeneous and the finite-time part of Theorem 1
            no longer follows.

    Raises:
        GainError: If a gain is not positive diagonal of the robot's size,
            ``a1`` is outside (0, 1) or ``a2`` outside (0, 1).
    """

    finite_time = True
    gain_names = ("Kp", "Kd", "a1", "a2")
    cli_name = "fidc"
    #: Its C++ twin in the engine (src/engine/laws.cpp).
    engine_name = "fidc"
    default_gains = {"Kp": 50.0, "Kd": 25.0, "a1": 0.5}
    gain_help = "Kp=50 Kd=25 a1=0.5 (a2 = 2 a1/(1+a1)), acceleration units"
    # Kp sig(e)^a1 and Kd sig(de)^a2 are accelerations, e in rad.
    gain_units = {"Kp": "1/s²", "Kd": "s^(a2-2)", "a1": "-", "a2": "-"}

    def __init__(self, robot, *, Kp, Kd, a1, a2=None):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot)
        self.Kp, self.Kd, self.a1, self.a2 = signed_power_pd(
            Kp, Kd, a1, a2, robot.nv, _WHERE
        )
        a2_theory = 2.0 * self.a1 / (1.0 + self.a1)
        if np.isclose(self.a2, a2_theory, rtol=1e-12, atol=0.0):
            self.homogeneity_degree = self.a1 - 1.0
            self.homogeneity_weights = (2.0, self.a1 + 1.0)
        else:
            self.finite_time = False
            warnings.warn(
                f"a2={self.a2!r} differs from 2*a1/(1+a1)={a2_theory!r} "
                f"({_WHERE}): the error dynamics is not homogeneous and the "
                "finite-time proof of Theorem 1 no longer holds",
                UserWarning,
                stacklevel=3,  # the caller of FIDC(...), past the metaclass
            )

    def acceleration(self, e, de, a_d):
        r"""Return the commanded acceleration of Eq. (7), (..., nv).

        .. math:: \ddot q_d - K_p \mathrm{Sig}(e)^{a_1}
                  - K_d \mathrm{Sig}(\dot e)^{a_2}
        """
        return a_d - self.Kp * sig(e, self.a1) - self.Kd * sig(de, self.a2)
