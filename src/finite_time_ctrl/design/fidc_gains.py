r"""FIDC gains for a settling time, from one scalar solve and the scaling law.

Homogeneity gives FIDC a dial: scaling a joint's gains to
:math:`(c^2 k_p,\ c^{2 - a_2} k_d)` runs its exact-model error
:math:`e(t)` as :math:`e(c\,t)`, c times faster, to any tolerance
(docs/theory.md). So each joint needs one settling-time computation with
reference gains :math:`(1, \zeta)`, where :math:`\zeta = k_d /
k_p^{(2 - a_2)/2}` is the one shape parameter the scaling leaves (the
"damping"), and then :math:`c = T_1 / T^*`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import positive_number
from ..controllers import FIDC
from ..exceptions import GainError, SettingError, ShapeError
from ._scalar import ScalarFIDC
from .settling import check_tolerance

#: Default damping shape :math:`\zeta = k_d / k_p^{(2-a_2)/2}`: the
#: paper's link 1 (Kp = 50, Kd = 25, a1 = 0.5) has 25 / 50^(2/3) = 1.84.
DAMPING = 1.84


@dataclass(frozen=True)
class FIDCDesign:
    """Per-joint FIDC gains designed for a settling time.

    Attributes:
        Kp: Position gains, shape (nv,).
        Kd: Velocity gains, shape (nv,).
        a1: Position exponent.
        a2: Velocity exponent, ``2 a1 / (1 + a1)``.
        settling_time: The specification T* [s].
        tol: The tolerance settled to [rad], or None (exactly zero).
        predicted: Each joint's predicted settling time, (nv,) [s]: T*,
            or 0 for a joint that starts without error.
        speedup: Each joint's c against the reference gains (1, damping).
        e0: Initial position errors, (nv,) [rad].
        de0: Initial velocity errors, (nv,) [rad/s].
    """

    Kp: np.ndarray
    Kd: np.ndarray
    a1: float
    a2: float
    settling_time: float
    tol: float | None
    predicted: np.ndarray
    speedup: np.ndarray
    e0: np.ndarray
    de0: np.ndarray

    @property
    def gains(self) -> dict:
        """The gains as ``ftc track --gains`` and :class:`FIDC` take them."""
        return {
            "Kp": [float(x) for x in self.Kp],
            "Kd": [float(x) for x in self.Kd],
            "a1": float(self.a1),
        }

    def scaled(self, c: float) -> dict:
        """Return the gains of a uniform speed-up by ``c`` (all joints)."""
        return {
            "Kp": [float(x) for x in c**2 * self.Kp],
            "Kd": [float(x) for x in c ** (2.0 - self.a2) * self.Kd],
            "a1": float(self.a1),
        }

    def controller(self, robot, c: float = 1.0) -> FIDC:
        """Return the FIDC of these gains (sped up by ``c``) on ``robot``."""
        return FIDC(robot, **self.scaled(c))


def initial_errors(robot, trajectory, q0, v0=None):
    """Return (e0, de0) of Eq. (5) at the trajectory's start, (nv,) each.

    Raises:
        ShapeError: If ``q0`` or ``v0`` does not have the robot's size.
        SettingError: If ``q0`` or ``v0`` is not finite.
    """
    ref = trajectory(trajectory.t_start)
    q0 = np.asarray(q0, dtype=float)
    if q0.shape != (robot.nq,):
        raise ShapeError(
            f"q0 has shape {q0.shape} but the robot has nq={robot.nq}"
        )
    v0 = np.zeros(robot.nv) if v0 is None else np.asarray(v0, dtype=float)
    if v0.shape != (robot.nv,):
        raise ShapeError(
            f"v0 has shape {v0.shape} but the robot has nv={robot.nv}"
        )
    for name, x in (("q0", q0), ("v0", v0)):
        if not np.all(np.isfinite(x)):
            i = int(np.argmax(~np.isfinite(x)))
            raise SettingError(
                f"{name} must be finite; got {name}[{i}]={float(x[i])!r}"
            )
    e0 = robot.difference(ref.q, q0).reshape(robot.nv)
    return e0, v0 - ref.v


def fidc_gains_for(
    robot,
    trajectory,
    q0,
    v0=None,
    *,
    settling_time: float,
    a1: float = 0.5,
    damping: float = DAMPING,
    tol: float | None = None,
) -> FIDCDesign:
    r"""Return per-joint FIDC gains settling every joint by ``settling_time``.

    For joint j with initial error :math:`x_0 = (e_{0j}, \dot e_{0j})`,
    the reference gains :math:`(1, \zeta)` settle in :math:`T_1(x_0)`
    (:func:`~finite_time_ctrl.design.settling_time`), and the design is
    :math:`c_j = T_1 / T^*`, :math:`K_{p,j} = c_j^2`,
    :math:`K_{d,j} = \zeta c_j^{2 - a_2}`: exact-model, continuous-time
    settling at exactly :math:`T^*` (to zero, or last below ``tol``). A
    joint that starts without error gets the gains that settle a unit
    error (1 rad, at rest) in :math:`T^*`.

    What this does not cover: the sampled loop adds its effect (a floor,
    :func:`~finite_time_ctrl.design.predicted_floor`, and a shift of the
    settling instant by about a period), and a model mismatch changes the
    error dynamics itself; Eq. (9) then holds only approximately.

    Args:
        robot: The nominal robot (its size and Lie groups).
        trajectory: The reference; its start gives the initial error.
        q0: Initial configuration, shape (nq,).
        v0: Initial velocity, shape (nv,); zero if omitted.
        settling_time: The specification T* > 0 [s].
        a1: Position exponent of Eq. (7), in (0, 1).
        damping: The shape :math:`\zeta = k_d / k_p^{(2 - a_2)/2} > 0`.
        tol: None (settle to exactly zero) or a tolerance > 0 [rad].

    Returns:
        The :class:`FIDCDesign`.

    Raises:
        SettingError: If ``settling_time`` or ``tol`` is not a finite
            number > 0.
        GainError: If ``a1`` is outside (0, 1) or ``damping`` is not > 0.
        ShapeError: If ``q0`` or ``v0`` has the wrong size.
        SettingError: If ``q0`` or ``v0`` is not finite (also).
    """
    T_star = _positive(settling_time, "settling_time", "[s]")
    tol = check_tolerance(tol)
    if not (isinstance(a1, (int, float)) and 0.0 < a1 < 1.0):
        raise GainError(
            f"a1 must lie in the open interval (0, 1) (Eq. (7) of "
            f"[SuZheng2011]); got a1={a1!r}"
        )
    if not (
        isinstance(damping, (int, float))
        and math.isfinite(damping)
        and damping > 0
    ):
        raise GainError(
            f"damping must be a finite number > 0 (kd / kp^((2-a2)/2)); got "
            f"damping={damping!r}"
        )
    a1 = float(a1)
    a2 = 2.0 * a1 / (1.0 + a1)
    e0, de0 = initial_errors(robot, trajectory, q0, v0)
    law = ScalarFIDC(1.0, damping, a1, a2)
    c = np.empty(robot.nv)
    predicted = np.empty(robot.nv)
    solved: dict = {}  # joints with the same initial error share c
    for j in range(robot.nv):
        key = (float(e0[j]), float(de0[j]))
        if key not in solved:
            solved[key] = _speedup(law, *key, T_star, tol)
        c[j], predicted[j] = solved[key]
    return FIDCDesign(
        Kp=c**2,
        Kd=damping * c ** (2.0 - a2),
        a1=a1,
        a2=a2,
        settling_time=T_star,
        tol=tol,
        predicted=predicted,
        speedup=c,
        e0=e0,
        de0=de0,
    )


def _speedup(law, e0, de0, T_star, tol):
    r"""Return (c, predicted time) settling (e0, de0) in T* with law x c.

    With gains :math:`(c^2, \zeta c^{2-a_2})` the error from
    :math:`(e_0, \dot e_0)` is :math:`\hat e(c t)`, where
    :math:`\hat e` is the reference gains' error from
    :math:`(e_0, \dot e_0 / c)`; so c solves
    :math:`T_1(e_0, \dot e_0 / c) / c = T^*`. Without an initial velocity
    error that is :math:`c = T_1(e_0, 0) / T^*`; with one, secant steps on
    :math:`\log c` kept inside a bracket (the time falls with c).
    """

    def time(c):
        return law.flow(e0, de0 / c, tol=tol) / c

    if law.flow(e0, de0, tol=tol) <= 0.0:
        # Nothing to settle (or within tol already): a unit error instead.
        return law.flow(1.0, 0.0, tol=tol) / T_star, 0.0
    c = law.flow(e0, de0, tol=tol) / T_star
    if de0 == 0.0:
        return c, T_star

    # Bracket the root in log c, then secant steps kept inside it.
    def g(x):
        return math.log(time(math.exp(x)) / T_star)

    lo = hi = math.log(c)
    g_lo = g_hi = g(lo)
    while g_lo < 0.0:  # settles too early: slower gains
        lo -= 1.0
        g_lo = g(lo)
    while g_hi > 0.0:
        hi += 1.0
        g_hi = g(hi)
    (x0, g0), (x1, g1) = (lo, g_lo), (hi, g_hi)
    # Stop at 1e-10 relative in time: ten times the flow's own accuracy.
    for _ in range(60):
        if hi - lo < 1e-10:
            break
        x = x1 - g1 * (x1 - x0) / (g1 - g0) if g1 != g0 else lo
        if not lo < x < hi:
            x = 0.5 * (lo + hi)
        gx = g(x)
        if abs(gx) < 1e-10:
            lo = hi = x
            break
        if gx > 0.0:
            lo = x
        else:
            hi = x
        (x0, g0), (x1, g1) = (x1, g1), (x, gx)
    c = math.exp(0.5 * (lo + hi))
    return c, time(c)


def _positive(x, name, unit):
    return positive_number(x, name, unit)
