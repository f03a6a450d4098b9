"""Checks of scalar settings, written once for every module that takes one."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .exceptions import SettingError


def positive_number(value, name: str, unit: str = "", context: str = ""):
    """Return ``value`` as a float after checking it is finite and > 0.

    Python and NumPy reals are accepted; a bool is not a number here. A
    NumPy float narrower than 64 bits is read as its shortest decimal:
    ``np.float32(1e-3)`` is 0.0010000000475 in binary, and the number meant
    is 0.001.

    Args:
        value: The setting.
        name: Its name, for the message.
        unit: Its unit, e.g. ``"[s]"``, for the message.
        context: What it is, e.g. ``", the control period of FIDC"``.

    Raises:
        SettingError: Naming the setting, the valid range and the value.
    """
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Real)
        or not math.isfinite(value)
        or value <= 0
    ):
        unit = f" {unit}" if unit else ""
        raise SettingError(
            f"{name} must be a finite number > 0{unit}{context}; got "
            f"{name}={value!r}"
        )
    if isinstance(value, np.floating) and value.dtype.itemsize < 8:
        return float(str(value))
    return float(value)


def integer_at_least_one(value, name: str, owner: str) -> int:
    """Return ``value`` as an int after checking it is an integer >= 1.

    Args:
        value: The setting (a bool is not an integer here).
        name: Its name, for the message.
        owner: What takes it, for the message.

    Raises:
        SettingError: Naming the owner, the setting, the range and the value.
    """
    return _integer_at_least(value, 1, name, owner)


def _integer_at_least(value, low: int, name: str, owner: str) -> int:
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Integral)
        or value < low
    ):
        raise SettingError(
            f"{owner}: {name} must be an integer >= {low}; got "
            f"{name}={value!r}"
        )
    return int(value)


#: Most control periods a rollout may count: beyond 2**53, ``k * dt`` no
#: longer names distinct instants in double precision.
MAX_PERIODS = 2**53


def real_array(value, name: str, error: type[Exception] = SettingError):
    """Return ``value`` as a float array, or say it is not numbers.

    Args:
        value: A number or a nested sequence of numbers.
        name: What it is, for the message (``"q0"``).
        error: The error raised if it is not numbers.

    Raises:
        error: If NumPy cannot read it as real numbers (``"ab"``, a
            complex number, an object); the message names it and shows it.
    """
    if isinstance(value, (str, bytes)):
        raise error(f"{name} must be numbers; got the text {shown(value)}")
    try:
        out = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{name} must be numbers; got {shown(value)}") from None
    return out


def shown(value, width: int = 60) -> str:
    """Return ``repr(value)``, cut to ``width`` characters for a message."""
    text = repr(value)
    return text if len(text) <= width else text[: width - 3] + "..."


def period_count(t_final: float, dt: float, names=("t_final", "dt")) -> int:
    """Return ``round(t_final / dt)``, checking that it is countable.

    Args:
        t_final: Duration [s], finite and > 0.
        dt: Control period [s], finite and > 0.
        names: How the two are called where they were given, for the
            message (``("--t-final", "--dt")`` on the command line).

    Raises:
        SettingError: If ``t_final / dt`` overflows or exceeds
            :data:`MAX_PERIODS` (``dt=5e-324`` or ``t_final=1e308``).
    """
    ratio = t_final / dt
    if not (math.isfinite(ratio) and ratio <= MAX_PERIODS):
        t_name, dt_name = names
        raise SettingError(
            f"{t_name} / {dt_name} must be at most 2**53 periods (the "
            f"instants k * dt a double tells apart); got {t_name}="
            f"{t_final!r} s, {dt_name}={dt!r} s (ratio {ratio:.6g}): "
            f"lengthen {dt_name} or shorten {t_name}"
        )
    return round(ratio)


def per_joint(value, nv: int, name: str, owner: str, unit: str = ""):
    """Return a per-joint setting as a read-only float array (nv,).

    Args:
        value: A number (every joint) or a sequence of nv numbers.
        nv: Number of velocities.
        name: Its name, for the message.
        owner: What takes it, for the message.
        unit: Its unit, e.g. ``"[rad]"``, for the message.

    Raises:
        SettingError: If it is not a number or nv numbers, all finite.
    """
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is not None and arr.ndim == 0:
        arr = np.full(nv, float(arr))
    unit = f" {unit}" if unit else ""
    if (
        arr is None
        or isinstance(value, bool)
        or arr.shape != (nv,)
        or not np.all(np.isfinite(arr))
    ):
        raise SettingError(
            f"{owner}: {name} must be a finite number{unit} or {nv} of them "
            f"(one per joint); got {name}={value!r}"
        )
    arr.flags.writeable = False
    return arr


def non_negative_per_joint(value, nv: int, name: str, owner: str, unit=""):
    """Return a per-joint setting >= 0 as a read-only float array (nv,).

    Raises:
        SettingError: As :func:`per_joint`, or if an entry is negative.
    """
    arr = per_joint(value, nv, name, owner, unit)
    if np.any(arr < 0):
        i = int(np.argmax(arr < 0))
        raise SettingError(
            f"{owner}: {name} must be >= 0 on every joint; got "
            f"{name}[{i}]={float(arr[i])!r}"
        )
    return arr


def seed_value(value, owner: str) -> int:
    """Return a random seed: an integer >= 0.

    Raises:
        SettingError: If it is not one (a bool is not a seed).
    """
    return _integer_at_least(value, 0, "seed", owner)


def positive_per_joint(value, nv: int, name: str, owner: str, unit: str = ""):
    """Return a per-joint bound > 0 (``inf``: none) as a read-only (nv,).

    Raises:
        SettingError: If it is not a number or nv numbers, each > 0 (NaN
            is not).
    """
    try:
        arr = np.array(np.broadcast_to(np.asarray(value, float), (nv,)))
    except (TypeError, ValueError):
        arr = np.full(nv, np.nan)
    if isinstance(value, bool) or not np.all(arr > 0):
        unit = f" {unit}" if unit else ""
        raise SettingError(
            f"{owner}: {name} must be > 0{unit} (inf: none), a number or "
            f"{nv} of them; got {name}={value!r}"
        )
    arr.flags.writeable = False
    return arr
