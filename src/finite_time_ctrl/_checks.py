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
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Integral)
        or value < 1
    ):
        raise SettingError(
            f"{owner}: {name} must be an integer >= 1; got {name}={value!r}"
        )
    return int(value)
