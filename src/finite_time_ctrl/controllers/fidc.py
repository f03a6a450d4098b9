"""Finite-time inverse dynamics control (FIDC), Eq. (7) of [SuZheng2011]_."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
from numpy import copysign, fabs, power

from .. import _fast
from ._gains import diagonal_gain, exponent_in
from .base import Controller

_WHERE = "Eq. (7) of [SuZheng2011]"


class FIDC(Controller):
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

    def __init__(self, robot, *, Kp, Kd, a1, a2=None):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot)
        nv = robot.nv
        self.Kp = diagonal_gain(Kp, nv, "Kp", _WHERE)
        self.Kd = diagonal_gain(Kd, nv, "Kd", _WHERE)
        self.a1 = exponent_in(a1, 0.0, 1.0, "a1", _WHERE)
        a2_theory = 2.0 * self.a1 / (1.0 + self.a1)
        if a2 is None:
            self.a2 = a2_theory
        else:
            self.a2 = exponent_in(a2, 0.0, 1.0, "a2", _WHERE)
            if not np.isclose(self.a2, a2_theory, rtol=1e-12, atol=0.0):
                warnings.warn(
                    f"a2={self.a2!r} differs from 2*a1/(1+a1)="
                    f"{a2_theory!r} ({_WHERE}): the error dynamics is not "
                    "homogeneous and the finite-time proof of Theorem 1 no "
                    "longer holds",
                    UserWarning,
                    stacklevel=2,
                )
        # The hot path reads the exponents as 0-d arrays: NumPy converts a
        # Python float operand on every call, which costs half the power.
        # Build a new controller to change them.
        self._a1, self._a2 = np.array(self.a1), np.array(self.a2)
        # The compiled path (_fast.kernels.fidc): |e| and |de| into one
        # workspace, both powers in one NumPy call made from C (exponents
        # per entry: the same bits as two calls with 0-d exponents), the
        # rest in C, then the RNEA called back. NumPy's `x ** 0.5` with a
        # 0-d exponent is sqrt, not pow: the kernel takes sqrt itself for
        # an exponent of 0.5. One scratch buffer, [w | p | a_cmd].
        self._bind_scratch()
        self._exponents = np.repeat([self.a1, self.a2], nv)
        self._sqrt_flags = int(self.a1 == 0.5) | 2 * int(self.a2 == 0.5)
        if np.isclose(self.a2, a2_theory, rtol=1e-12, atol=0.0):
            self.homogeneity_degree = self.a1 - 1.0
            self.homogeneity_weights = (2.0, self.a1 + 1.0)
        else:
            self.finite_time = False

    def _bind_scratch(self):
        """Make the compiled path's buffer [w | p | a_cmd] and its views."""
        nv = self.robot.nv
        self._scratch = np.empty(5 * nv)
        self._w = self._scratch[: 2 * nv]
        self._p = self._scratch[2 * nv : 4 * nv]
        self._a_cmd = self._scratch[4 * nv :]

    def __getstate__(self):
        """Pickle without the scratch buffer (rebuilt on unpickling)."""
        state = self.__dict__.copy()
        for name in ("_scratch", "_w", "_p", "_a_cmd"):
            state.pop(name, None)
        return state

    def __setstate__(self, state):
        """Restore a pickled FIDC; its views must view its own buffer."""
        # Pickle and deepcopy copy views as separate arrays: the kernel
        # would write into one buffer and NumPy's power into another.
        self.__dict__.update(state)
        self._bind_scratch()

    def compute_torque(self, q, v, q_d, v_d, a_d):
        """Return Eq. (7) as ``rnea(q, v, a_cmd) + D v``, shape (nv,)."""
        # The hot path of every rollout: each NumPy call on a short vector
        # costs about as much as the RNEA itself, so the feedback is written
        # with as few of them as possible. Kp > 0, hence
        # Kp Sig(e)^a1 = copysign(Kp |e|^a1, e), Eq. (6).
        kernels = _fast.kernels
        if kernels is not None and self._euclidean:
            robot = self.robot
            try:
                return kernels.fidc(
                    power,
                    q,
                    q_d,
                    v,
                    v_d,
                    a_d,
                    self.Kp,
                    self.Kd,
                    self._scratch,
                    self._w,
                    self._p,
                    self._a_cmd,
                    self._exponents,
                    self._sqrt_flags,
                    pin.rnea,
                    self._model,
                    self._data,
                    robot.damping if robot._has_damping else None,
                )
            except _fast.KERNEL_INPUT_ERRORS:
                pass
        a_cmd = self._feedback(q, v, q_d, v_d, a_d)
        return self._rnea_torque(q, v, a_cmd)

    def _feedback(self, q, v, q_d, v_d, a_d):
        """Return the commanded acceleration of Eq. (7) with NumPy."""
        e = self._position_error(q, q_d)
        de = v - v_d
        return (
            a_d
            - copysign(self.Kp * fabs(e) ** self._a1, e)
            - copysign(self.Kd * fabs(de) ** self._a2, de)
        )

    def _gains(self):
        return {"Kp": self.Kp, "Kd": self.Kd, "a1": self.a1, "a2": self.a2}
