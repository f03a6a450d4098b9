"""Computed-torque PID: inverse dynamics control with integral action."""

from __future__ import annotations

import numpy as np

from ..exceptions import GainError, SettingError
from ..gains import diagonal_gain
from .idc import IDC

_WHERE = "the computed-torque PID law"


class PID(IDC):
    r"""Computed-torque PID, the stateful extension of Eq. (17).

    .. math::
        \tau = M(q)\,[\ddot q_d - K_p e - K_i z - K_d \dot e]
               + C(q, \dot q)\dot q + D\dot q + g(q),
        \qquad \dot z = e

    Beyond [SuZheng2011]_: the textbook integral action of computed-torque
    control (Spong, Hutchinson and Vidyasagar, *Robot Modeling and
    Control*, 2006, Section 8.3). The integral ``z`` is the law's state,
    one row per rollout: :meth:`init_state` makes it zero,
    :meth:`update_state` adds ``dt * e(t_k)`` (the rectangle rule over the
    period the torque is held). With an exact model each joint's error
    obeys :math:`\dddot z + K_d \ddot z + K_p \dot z + K_i z = 0`, stable
    if and only if :math:`K_i < K_p K_d` (Routh–Hurwitz). A constant
    torque the model does not know (an unmodelled payload held still)
    leaves IDC a steady error :math:`e = M^{-1}\Delta / K_p`; the integral
    removes it.

    Args:
        robot: Nominal robot model.
        Kp: Proportional gain, positive diagonal [1/s^2].
        Ki: Integral gain, positive diagonal [1/s^3], ``Ki < Kp Kd``.
        Kd: Derivative gain, positive diagonal [1/s].

    Raises:
        GainError: If a gain is not positive diagonal of the robot's size,
            or ``Ki >= Kp Kd`` on a joint.
    """

    gain_names = ("Kp", "Ki", "Kd")
    cli_name = "pid"
    #: Its C++ twin in the engine (src/engine/laws.cpp).
    engine_name = "pid"
    default_gains = {"Kp": 50.0, "Ki": 100.0, "Kd": 25.0}
    gain_help = "Kp=50 Ki=100 Kd=25 (Ki < Kp Kd), acceleration units"
    gain_units = {"Kp": "1/s²", "Ki": "1/s³", "Kd": "1/s"}

    def __init__(self, robot, *, Kp, Ki, Kd):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot, Kp=Kp, Kd=Kd)
        self.Ki = diagonal_gain(Ki, robot.nv, "Ki", _WHERE)
        bad = self.Ki >= self.Kp * self.Kd
        if np.any(bad):
            i = int(np.argmax(bad))
            limit = float(self.Kp[i] * self.Kd[i])
            raise GainError(
                f"Ki must be < Kp*Kd on every joint for the error dynamics "
                f"to be stable (Routh-Hurwitz, {_WHERE}); got Ki[{i}]="
                f"{float(self.Ki[i])!r} >= Kp*Kd={limit!r}"
            )

    def init_state(self, n):
        """Return the integral of the error at t = 0: zeros (N, nv)."""
        return np.zeros((n, self.robot.nv))

    def update_state(self, state, q, v, q_d, v_d, a_d, *, t=0.0, dt=None):
        """Return ``z + dt * e(t_k)``, the integral one period later.

        Raises:
            SettingError: If ``dt`` is None (the period is needed).
        """
        if dt is None:
            raise SettingError(
                "PID.update_state integrates the error over the period: "
                "give dt"
            )
        e, _ = self.errors(q, v, q_d, v_d)
        return state + dt * e

    def batch_torques(
        self, q, v, q_d, v_d, a_d, state=None, *, t=0.0, dt=None, w=None
    ):
        """Return the PID torque, shape (N, nv); ``state`` is z (N, nv)."""
        e, de = self.errors(q, v, q_d, v_d)
        a = self.acceleration(e, de, a_d)
        if state is not None:
            a = a - self.Ki * state
        if w is not None:
            a = a - w
        return self.robot.inverse_dynamics(q, v, a)
