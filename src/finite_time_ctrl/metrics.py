"""Performance figures of a rollout, per joint: pure functions of a Rollout.

Every function takes a :class:`~finite_time_ctrl.Rollout` and explicit
thresholds, and returns one value per velocity (joint).
"""

from __future__ import annotations

import numpy as np

from ._checks import positive_number
from .metric_records import JointMetrics
from .rollout import Rollout

__all__ = [
    "JointMetrics",
    "SETTLING_TOLERANCES",
    "final_abs_error",
    "initial_torque",
    "joint_metrics",
    "peak_abs_torque",
    "rms_error",
    "rms_torque",
    "saturation_fraction",
    "settling_time",
    "torque_rms_second_difference",
]

#: Tolerances [rad] of the settling times reported by :func:`joint_metrics`.
SETTLING_TOLERANCES = (1e-2, 1e-3, 1e-4)


def settling_time(rollout: Rollout, tol: float = 1e-3) -> np.ndarray:
    """Return, per joint, the first time after which ``|e| < tol`` to the end.

    Args:
        rollout: The rollout.
        tol: Tolerance on the position error [rad or m], > 0.

    Returns:
        Per joint, the time [s] of the first sample from which every later
        sample has ``|e| < tol``, shape (nv,); NaN where the last sample
        does not (the joint has not settled). Before 0.3 a list with
        ``None`` there.

    Raises:
        SettingError: If ``tol`` is not a number > 0.
    """
    positive_number(tol, "tol", "[rad or m]")
    inside = np.abs(rollout.e) < tol
    out = np.full(inside.shape[1], np.nan)
    for j in range(inside.shape[1]):
        col = inside[:, j]
        if not col[-1]:
            continue
        outside = np.flatnonzero(~col)
        k = 0 if outside.size == 0 else int(outside[-1]) + 1
        out[j] = float(rollout.t[k])
    return out


def peak_abs_torque(rollout: Rollout):
    """Return per joint ``(max |tau|, time of the max)`` [N m], [s]."""
    k = np.argmax(np.abs(rollout.tau), axis=0)
    cols = np.arange(rollout.tau.shape[1])
    return np.abs(rollout.tau[k, cols]), rollout.t[k]


def initial_torque(rollout: Rollout) -> np.ndarray:
    """Return the torque at t = 0 per joint, shape (nv,), [N m]."""
    return rollout.tau[0].copy()


def final_abs_error(rollout: Rollout):
    """Return per joint ``(|e|, |de|)`` at the last sample."""
    return np.abs(rollout.e[-1]), np.abs(rollout.de[-1])


def rms_error(rollout: Rollout) -> np.ndarray:
    """Return the root mean square of the position error per joint."""
    return np.sqrt(np.mean(rollout.e**2, axis=0))


def rms_torque(rollout: Rollout) -> np.ndarray:
    """Return the root mean square of the torque per joint [N m]."""
    return np.sqrt(np.mean(rollout.tau**2, axis=0))


def torque_rms_second_difference(rollout: Rollout) -> np.ndarray:
    r"""Return the RMS of the torque's second difference per joint [N m].

    :math:`\sqrt{\mathrm{mean}_k (\tau_{k+1} - 2\tau_k + \tau_{k-1})^2}`
    over the samples: a smoothness figure, large for a chattering torque
    (the paper claims FIDC's torque is smoother than CTSM's). It is not
    divided by dt², so compare rollouts of the same dt.
    """
    d2 = np.diff(rollout.tau, n=2, axis=0)
    if d2.shape[0] == 0:
        return np.zeros(rollout.tau.shape[1])
    return np.sqrt(np.mean(d2**2, axis=0))


def saturation_fraction(rollout: Rollout):
    """Return per joint the fraction of samples whose torque was clipped.

    Returns:
        An array of shape (nv,) in [0, 1], or ``None`` if the rollout was
        simulated without ``saturate=True``.
    """
    if rollout.saturated is None:
        return None
    return np.mean(rollout.saturated, axis=0)


def joint_metrics(
    rollout: Rollout, tolerances=SETTLING_TOLERANCES
) -> list[JointMetrics]:
    """Return the per-joint figures written to ``metrics.json``.

    Args:
        rollout: The rollout.
        tolerances: Settling tolerances; keys are formatted as ``"1e-3"``.

    Returns:
        One :class:`~finite_time_ctrl.metric_records.JointMetrics` per
        joint: ``tau0``, ``peak_abs_tau``, ``t_peak_abs_tau``,
        ``settling_time`` (by tolerance, seconds, NaN if not settled),
        ``final_abs_e``, ``final_abs_de``, ``rms_e``, ``rms_tau``,
        ``tau_rms_second_difference`` and ``saturation_fraction`` (None
        unless simulated with ``saturate=True``). Each reads as the dict
        of ``metrics.json`` too (``m["rms_e"]``; ``None`` for a settling
        time not reached).
    """
    peak, t_peak = peak_abs_torque(rollout)
    tau0 = initial_torque(rollout)
    fe, fde = final_abs_error(rollout)
    rms = rms_error(rollout)
    rms_tau = rms_torque(rollout)
    smooth = torque_rms_second_difference(rollout)
    settle = {
        tolerance_key(tol): settling_time(rollout, tol) for tol in tolerances
    }
    saturation = saturation_fraction(rollout)
    return [
        JointMetrics(
            tau0=float(tau0[j]),
            peak_abs_tau=float(peak[j]),
            t_peak_abs_tau=float(t_peak[j]),
            settling_time={k: float(v[j]) for k, v in settle.items()},
            final_abs_e=float(fe[j]),
            final_abs_de=float(fde[j]),
            rms_e=float(rms[j]),
            rms_tau=float(rms_tau[j]),
            tau_rms_second_difference=float(smooth[j]),
            saturation_fraction=None
            if saturation is None
            else float(saturation[j]),
        )
        for j in range(rollout.tau.shape[1])
    ]


def tolerance_key(tol: float) -> str:
    """Format 1e-3 as ``"1e-3"`` (no zero padding in the exponent)."""
    mantissa, exponent = f"{tol:e}".split("e")
    mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{int(exponent)}"
