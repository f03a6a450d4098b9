"""The gain helpers: validation of controller gains, shared by every law.

A law of your own validates its gains with these in ``__init__``
(docs/controllers.md): each returns a read-only array and raises a
:class:`~finite_time_ctrl.exceptions.GainError` naming the gain, the valid
set, the value and the equation.
"""

from __future__ import annotations

import numpy as np

from .exceptions import GainError


def _floats(value, name) -> np.ndarray:
    """Return ``value`` as a new float array (made read-only later)."""
    try:
        return np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise GainError(
            f"{name} must be a number, a list of numbers or a diagonal "
            f"matrix; got {value!r}"
        ) from None


def diagonal_gain(value, nv: int, name: str, where: str) -> np.ndarray:
    """Return a positive diagonal gain as its diagonal, shape (nv,).

    Args:
        value: A positive scalar (the same on every joint), a vector of
            shape (nv,) or a diagonal matrix of shape (nv, nv).
        nv: Number of velocities of the controller's robot.
        name: The gain's name, for messages.
        where: The equation that defines the gain, for messages.

    Raises:
        GainError: If the shape is wrong, an off-diagonal entry is non-zero,
            or an entry is not a finite number > 0.
    """
    arr = _floats(value, name)
    if arr.ndim == 0:
        arr = np.full(nv, float(arr))
    elif arr.ndim == 2:
        if arr.shape != (nv, nv):
            raise GainError(
                f"{name} has shape {arr.shape} but the robot has nv={nv}; "
                f"expected a scalar, shape ({nv},) or ({nv}, {nv})"
            )
        off = arr - np.diag(np.diag(arr))
        if np.any(off != 0.0):
            i, j = np.argwhere(off != 0.0)[0]
            raise GainError(
                f"{name} must be diagonal ({where}); got {name}[{i}, {j}]="
                f"{float(arr[i, j])!r}"
            )
        arr = np.diag(arr).copy()
    elif arr.shape != (nv,):
        raise GainError(
            f"{name} has shape {arr.shape} but the robot has nv={nv}; "
            f"expected a scalar, shape ({nv},) or ({nv}, {nv})"
        )
    bad = ~(np.isfinite(arr) & (arr > 0.0))
    if np.any(bad):
        i = int(np.argmax(bad))
        raise GainError(
            f"{name} must be positive definite diagonal: every entry a finite "
            f"number > 0 ({where}); got {name}[{i}]={float(arr[i])!r}"
        )
    arr.flags.writeable = False  # controllers are immutable
    return arr


def exponent_in(
    value, low: float, high: float, name: str, where: str, nv: int = 0
):
    """Return an exponent that lies in the open interval (low, high).

    Args:
        value: A scalar, or with ``nv > 0`` also a vector of shape (nv,)
            or a diagonal matrix (nv, nv).
        low: Exclusive lower bound.
        high: Exclusive upper bound.
        name: The exponent's name, for messages.
        where: The equation that bounds it, for messages.
        nv: 0 for a scalar exponent, else the number of velocities.

    Raises:
        GainError: If a value is outside (low, high) or the shape is wrong.
    """
    arr = _floats(value, name)
    if nv:
        if arr.ndim == 0:
            arr = np.full(nv, float(arr))
        elif arr.ndim == 2 and arr.shape == (nv, nv):
            off = arr - np.diag(np.diag(arr))
            if np.any(off != 0.0):
                raise GainError(f"{name} must be diagonal ({where})")
            arr = np.diag(arr).copy()
        elif arr.shape != (nv,):
            raise GainError(
                f"{name} has shape {arr.shape} but the robot has nv={nv}; "
                f"expected a scalar, shape ({nv},) or ({nv}, {nv})"
            )
    elif arr.ndim != 0:
        raise GainError(f"{name} must be a scalar; got shape {arr.shape}")
    flat = np.atleast_1d(arr)
    bad = ~(np.isfinite(flat) & (flat > low) & (flat < high))
    if np.any(bad):
        i = int(np.argmax(bad))
        val = float(flat[i])
        shown = f"{name}={val!r}" if not nv else f"{name}[{i}]={val!r}"
        raise GainError(
            f"{name} must lie in the open interval ({low:g}, {high:g}) "
            f"({where}); got {shown}"
        )
    if not nv:
        return float(arr)
    arr.flags.writeable = False  # controllers are immutable
    return arr


def signed_power_pd(Kp, Kd, a1, a2, nv: int, where: str):
    """Return the gains of a law ``Kp Sig(e)^a1 + Kd Sig(de)^a2``.

    ``a2`` defaults to ``2 a1 / (1 + a1)``, the homogeneous choice of
    Eq. (7); FIDC and CFPD+ both use this form.

    Returns:
        ``(Kp, Kd, a1, a2)``: two diagonals (nv,) and two floats.

    Raises:
        GainError: As :func:`diagonal_gain` and :func:`exponent_in`, with
            both exponents in (0, 1).
    """
    a1 = exponent_in(a1, 0.0, 1.0, "a1", where)
    return (
        diagonal_gain(Kp, nv, "Kp", where),
        diagonal_gain(Kd, nv, "Kd", where),
        a1,
        2.0 * a1 / (1.0 + a1)
        if a2 is None
        else exponent_in(a2, 0.0, 1.0, "a2", where),
    )
