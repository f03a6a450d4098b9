"""Continuous finite-time PD plus control (CFPD+), Eq. (19)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .._sig import sig
from ..gains import signed_power_pd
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
    homogeneous-approximation argument. A torque-level law, it overrides
    :meth:`batch_torques` itself.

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
    gain_names = ("Kp", "Kd", "a1", "a2")
    cli_name = "cfpd"
    #: Its C++ twin in the engine (src/engine/laws.cpp).
    engine_name = "cfpd"
    label = "CFPD+"
    default_gains = {"Kp": 50.0, "Kd": 25.0, "a1": 0.5}
    gain_help = (
        "Kp=50 M_ii(q0), Kd=25 M_ii(q0), a1=0.5: CFPD+ is a torque-level\n"
        "        PD, so the gains are scaled per joint by the diagonal of "
        "M(q0)"
    )
    # A torque-level law: Kp sig(e)^a1 is a torque, e in rad.
    gain_units = {"Kp": "N m", "a1": "-", "a2": "-"}

    def __init__(self, robot, *, Kp, Kd, a1, a2=None):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot)
        self.Kp, self.Kd, self.a1, self.a2 = signed_power_pd(
            Kp, Kd, a1, a2, robot.nv, _WHERE
        )

    @classmethod
    def default_gains_for(cls, robot, q):
        """Scale the default Kp, Kd per joint by the diagonal of M(q)."""
        gains = dict(cls.default_gains)
        m = np.diag(robot.mass_matrix(q))
        gains["Kp"], gains["Kd"] = gains["Kp"] * m, gains["Kd"] * m
        return gains

    compensates_disturbance = True

    def batch_torques(
        self, q, v, q_d, v_d, a_d, state=None, *, t=0.0, dt=None, w=None
    ):
        """Return Eq. (19), shape (N, nv).

        An estimated acceleration disturbance ``w`` is cancelled through
        the nominal inertia: ``M (a_d - w)`` in place of ``M a_d``.
        """
        robot = self.robot
        model, data = robot.model, robot.data
        e, de = self.errors(q, v, q_d, v_d)
        # M a_d + g (+ D 0): the batched RNEA at zero velocity.
        a = a_d if w is None else a_d - w
        tau = robot.inverse_dynamics(q, np.zeros_like(v), a)
        for i in range(q.shape[0]):
            tau[i] += (
                pin.computeCoriolisMatrix(model, data, q[i], v[i]) @ v_d[i]
            )
        tau += robot.damping * v_d
        return tau - self.Kp * sig(e, self.a1) - self.Kd * sig(de, self.a2)
