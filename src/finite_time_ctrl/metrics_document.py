"""The ``metrics.json`` document: per-joint figures, units, provenance.

Written by ``ftc paper`` and ``ftc track``. It says what it is: the units
of every figure, the settings that produced the rollouts (robot,
controllers and gains, dt, substeps, integrator, trajectory, initial
state) and the versions of the library, Pinocchio and NumPy. Floats are
rounded to 12 significant digits, the precision they carry (a settling
time of 1505 periods of 1 ms is written 1.505, not 1.5050000000000001).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from . import metrics
from ._version import __version__
from .exceptions import FiniteTimeCtrlError
from .metric_records import UNITS


class ReportError(FiniteTimeCtrlError, ValueError):
    """A result cannot be reported: a figure of it is not finite."""


#: Format of the document; 2 added units, settings and versions; 3 each
#: stage of the loop (pipeline, disturbance) and the engine that ran it.
FORMAT = 3

_DIGITS = 12


def metrics_document(rollouts: dict, controllers: dict | None = None):
    """Return the ``metrics.json`` document of a set of rollouts.

    Args:
        rollouts: Rollouts keyed by controller label, simulated with the
            same settings (the settings are read from the first).
        controllers: The controllers by the same keys, for their gains;
            optional.

    Returns:
        A JSON-ready dict: ``format``, ``units``, ``versions``,
        ``settings`` and ``controllers`` (per label: ``joints``, the
        per-joint figures of :func:`~finite_time_ctrl.metrics.joint_metrics`,
        ``joint_names``, ``success``, ``status``, ``message``,
        ``controller`` and ``gains``).

    Raises:
        ReportError: If a figure is not finite (a rollout whose torques
            overflow when squared, say), naming it: JSON has no NaN or inf,
            and a result with one is not reported as a number.
    """
    import pinocchio as pin

    first = next(iter(rollouts.values()))
    s = first.settings
    settings = {
        key: s.get(key)
        for key in (
            "robot",
            "plant",
            "dt",
            "t_final",
            "saturate",
            "engine",
            "engine_reason",
            "trajectory",
            "q0",
            "v0",
        )
    }
    entries = {}
    for name, ro in rollouts.items():
        entry = {
            "joints": [j.to_dict() for j in metrics.joint_metrics(ro)],
            "joint_names": ro.settings.get("joint_names"),
            "success": ro.success,
            "status": ro.status,
            "message": ro.message,
            "controller": ro.settings.get("controller_repr"),
            "pipeline": ro.settings.get("pipeline"),
            "disturbance": ro.settings.get("disturbance"),
            "engine": ro.settings.get("engine"),
            "engine_reason": ro.settings.get("engine_reason"),
        }
        if controllers is not None and name in controllers:
            entry["gains"] = controllers[name].gains
        entries[name] = entry
    return rounded(
        {
            "format": FORMAT,
            "units": UNITS,
            "versions": {
                "finite_time_ctrl": __version__,
                "pinocchio": pin.__version__,
                "numpy": np.__version__,
            },
            "settings": settings,
            "controllers": entries,
        },
        where="metrics.json",
    )


def rounded(obj, digits: int = _DIGITS, where: str = "the report"):
    """Return ``obj`` with floats rounded to ``digits`` significant digits.

    Arrays become lists; mappings (typed records too), lists and tuples
    are walked.

    Args:
        obj: What to round.
        digits: Significant digits kept.
        where: Name of ``obj`` in error messages; entries are named
            ``where.key[i]`` below it.

    Raises:
        ReportError: If a float is not finite (JSON has no NaN or inf; a
            result with one is not reported as a number), naming it.
    """
    if isinstance(obj, Mapping):
        return {
            str(k): rounded(v, digits, f"{where}.{k}") for k, v in obj.items()
        }
    if isinstance(obj, (list, tuple)):
        return [rounded(v, digits, f"{where}[{i}]") for i, v in enumerate(obj)]
    if isinstance(obj, np.ndarray):
        return rounded(obj.tolist(), digits, where)
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        if not math.isfinite(x):
            raise ReportError(
                f"{where} is {x!r}: the rollout's numbers overflow double "
                f"precision, and a report holds finite numbers only; check "
                f"the model's masses and inertias, the gains and dt"
            )
        return float(f"{x:.{digits}g}")
    return obj
