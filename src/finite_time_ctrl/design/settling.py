r"""Settling times of FIDC's exact-model error dynamics, Eq. (9), per joint.

With an exact model the error of every joint obeys its own scalar
equation (Eq. 14), so its settling time is a property of the gains and of
the initial error alone: no rollout, no sampling. It is computed by the
staged, event-located integration of
:mod:`~finite_time_ctrl.design._scalar` (relative accuracy about 1e-11:
tightening the step tolerance from 1e-10 to 1e-13 moves the paper's
settling times by less than that). Two identities of the theory
(docs/theory.md) cross-check it:

* dilation (Lemma 1): :math:`T(\varepsilon^{r} x_0) = \varepsilon^{-k}
  T(x_0)` with :math:`k = a_1 - 1`, :math:`r = (2, a_1 + 1)`;
* gain scaling: :math:`(c^2 k_p, c^{2 - a_2} k_d)` settles in
  :math:`T / c`.
"""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import GainError, SettingError, ShapeError
from ._scalar import RTOL, ScalarFIDC


def _fidc_gains(controller):
    """Return (Kp, Kd, a1, a2) of an FIDC-like controller, checked."""
    missing = [
        n for n in ("Kp", "Kd", "a1", "a2") if not hasattr(controller, n)
    ]
    if missing:
        raise TypeError(
            f"settling_time needs an FIDC (gains Kp, Kd, a1, a2, Eq. (7) "
            f"of [SuZheng2011]); got {type(controller).__name__}"
        )
    if controller.homogeneity_degree is None:
        raise GainError(
            f"settling_time needs the homogeneous FIDC, a2 = 2 a1/(1 + a1) "
            f"(Eq. (9) of [SuZheng2011]); got a1={controller.a1!r}, "
            f"a2={controller.a2!r}: its error need not settle in finite time"
        )
    Kp, Kd = np.asarray(controller.Kp), np.asarray(controller.Kd)
    if Kp.ndim != 1:
        raise ShapeError(
            f"settling_time takes one controller, not a stacked batch; Kp "
            f"has shape {Kp.shape}"
        )
    return Kp, Kd, float(controller.a1), float(controller.a2)


def check_tolerance(tol):
    """Return ``tol`` as a float or None, after checking it.

    Raises:
        SettingError: If ``tol`` is given and not a finite number > 0.
    """
    if tol is None:
        return None
    try:
        value = float(tol)
    except (TypeError, ValueError):
        value = math.nan
    if isinstance(tol, bool) or not (math.isfinite(value) and value > 0):
        raise SettingError(
            f"tol must be None (settle to exactly 0) or a finite number > 0 "
            f"[rad]; got tol={tol!r}"
        )
    return value


def _errors(x, nv, name):
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0:
        arr = np.full(nv, float(arr))
    if arr.shape != (nv,):
        raise ShapeError(
            f"{name} has shape {arr.shape} but the controller's robot has "
            f"nv={nv}; expected a scalar or shape ({nv},)"
        )
    if not np.all(np.isfinite(arr)):
        i = int(np.argmax(~np.isfinite(arr)))
        raise SettingError(
            f"{name} must be finite; got {name}[{i}]={float(arr[i])!r}"
        )
    return arr


def settling_time(controller, e0, de0=0.0, *, tol=None, rtol=RTOL):
    r"""Return each joint's settling time under Eq. (9), shape (nv,), [s].

    The time the exact-model, continuous-time error of FIDC takes from
    ``(e0, de0)`` to reach zero (``tol=None``: the finite settling time of
    Theorem 1) or to fall for the last time below ``tol``.

    Args:
        controller: A :class:`~finite_time_ctrl.FIDC` (or
            :class:`~finite_time_ctrl.SampledFIDC`, whose continuous-time
            limit it is) with the homogeneous ``a2``.
        e0: Initial position errors, scalar or shape (nv,) [rad].
        de0: Initial velocity errors, scalar or shape (nv,) [rad/s].
        tol: None, or a position tolerance > 0 [rad].
        rtol: Relative accuracy of each integration step.

    Returns:
        The settling times, shape (nv,) [s].

    Raises:
        TypeError: If the controller is not an FIDC.
        GainError: If its ``a2`` is not ``2 a1 / (1 + a1)``.
        ShapeError: If ``e0`` or ``de0`` does not have the robot's size.
        SettingError: If ``tol`` is not a number > 0 or an error is not
            finite.
    """
    Kp, Kd, a1, a2 = _fidc_gains(controller)
    nv = Kp.shape[0]
    e0 = _errors(e0, nv, "e0")
    de0 = _errors(de0, nv, "de0")
    tol = check_tolerance(tol)
    return np.array(
        [
            ScalarFIDC(Kp[j], Kd[j], a1, a2).flow(
                e0[j], de0[j], rtol=rtol, tol=tol
            )
            for j in range(nv)
        ]
    )


def error_trajectory(kp, kd, a1, a2, e0, de0, t):
    r"""Return e, de, dde of Eq. (14) for one joint at the times ``t``.

    Cubic Hermite interpolation between the accepted steps of the
    integration (the steps are far finer than any control period); zero
    after the settling time.

    Args:
        kp: Position gain.
        kd: Velocity gain.
        a1: Position exponent.
        a2: Velocity exponent.
        e0: Initial position error [rad].
        de0: Initial velocity error [rad/s].
        t: Sample times >= 0, shape (K,) [s].

    Returns:
        Three arrays of shape (K,): [rad], [rad/s], [rad/s^2].
    """
    law = ScalarFIDC(kp, kd, a1, a2)
    points: list = []
    law.flow(e0, de0, record=points)
    pts = np.array(points)
    ts, x1, x2 = pts[:, 0], pts[:, 1], pts[:, 2]
    f2 = -kp * np.copysign(np.abs(x1) ** a1, x1) - kd * np.copysign(
        np.abs(x2) ** a2, x2
    )
    t = np.asarray(t, dtype=float)
    i = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 2)
    h = ts[i + 1] - ts[i]
    s = np.clip((t - ts[i]) / np.where(h > 0, h, 1.0), 0.0, 1.0)
    # Hermite basis on [0, 1] and its derivatives.
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    e = h00 * x1[i] + h10 * h * x2[i] + h01 * x1[i + 1] + h11 * h * x2[i + 1]
    de = h00 * x2[i] + h10 * h * f2[i] + h01 * x2[i + 1] + h11 * h * f2[i + 1]
    dde = -kp * np.copysign(np.abs(e) ** a1, e) - kd * np.copysign(
        np.abs(de) ** a2, de
    )
    after = t >= ts[-1]
    return (
        np.where(after, 0.0, e),
        np.where(after, 0.0, de),
        np.where(after, 0.0, dde),
    )
