r"""The sampled loop's floor: what a period dt leaves of the error.

Sampled with a zero-order hold, FIDC's error stops at a floor set by the
homogeneity weights (Levant 2005; docs/theory.md): tracking a moving
reference the hold acts as a perturbation of size O(dt) on
:math:`\ddot e`, which a degree-k homogeneous system turns into
:math:`|e| = O(dt^{r_1/(k + r_2)}) = O(dt^{1/a_1})`; regulating to a
constant, :math:`|e| = O(dt^{r_1/-k}) = O(dt^{2/(1 - a_1)})`. The theory
tests fit both exponents. A floor measured at one period therefore
predicts it at another, and the largest period that meets an accuracy.
"""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import SettingError


def floor_exponent(a1: float, tracking: bool = True) -> float:
    """Return p in floor = O(dt^p): ``1/a1`` tracking, ``2/(1-a1)`` not."""
    return 1.0 / a1 if tracking else 2.0 / (1.0 - a1)


def measured_floor(rollout, after: float) -> np.ndarray:
    """Return max ``|e|`` per joint over the samples at t >= ``after``, (nv,).

    Raises:
        SettingError: If no sample is at or after ``after``.
    """
    late = rollout.t >= after
    if not np.any(late):
        raise SettingError(
            f"the rollout ends at t={rollout.t[-1]:.6g} s, before "
            f"after={after!r} s: no sample to measure a floor on; run it "
            f"longer"
        )
    return np.abs(rollout.e[late]).max(axis=0)


def predicted_floor(floor, dt, dt_new, a1, tracking=True):
    """Return the floor at period ``dt_new`` from one measured at ``dt``.

    Args:
        floor: Measured floor per joint, (nv,) [rad].
        dt: The period it was measured at [s].
        dt_new: The period to predict at [s].
        a1: FIDC's position exponent.
        tracking: Whether the reference moves (else regulation).
    """
    p = floor_exponent(a1, tracking)
    return np.asarray(floor, dtype=float) * (dt_new / dt) ** p


def largest_period(floor, dt, accuracy, a1, tracking=True) -> float:
    """Return the largest period whose predicted floor is <= ``accuracy``.

    The joint with the largest floor decides.

    Raises:
        SettingError: If ``accuracy`` is not a finite number > 0.
    """
    if not (isinstance(accuracy, (int, float)) and math.isfinite(accuracy)):
        accuracy = math.nan
    if not accuracy > 0:
        raise SettingError(
            f"accuracy must be a finite number > 0 [rad]; got {accuracy!r}"
        )
    worst = float(np.max(floor))
    if worst == 0.0:
        return math.inf
    return dt * (accuracy / worst) ** (1.0 / floor_exponent(a1, tracking))
