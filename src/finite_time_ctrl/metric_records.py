"""The per-joint figures of a rollout as a typed record: JointMetrics.

:func:`~finite_time_ctrl.metrics.joint_metrics` returns one
:class:`JointMetrics` per joint. Numbers are floats; a settling time the
rollout never reached is NaN (with :meth:`JointMetrics.settled` saying
so), never ``None`` inside numbers; the saturation fraction is a typed
optional field, None when saturation was off. The mapping view
(``m["rms_e"]``, ``dict(m)``) is the JSON of ``metrics.json``, where a
settling time not reached is ``null`` as it always was.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

#: Units of each figure (prismatic joints: m for rad, N for N m).
UNITS = {
    "tau0": "N m",
    "peak_abs_tau": "N m",
    "t_peak_abs_tau": "s",
    "settling_time": "s (tolerances in rad)",
    "final_abs_e": "rad",
    "final_abs_de": "rad/s",
    "rms_e": "rad",
    "rms_tau": "N m",
    "tau_rms_second_difference": "N m",
    "saturation_fraction": "1",
}


@dataclass(frozen=True)
class JointMetrics(Mapping):
    """The figures of one joint over a rollout.

    Attributes:
        tau0: Torque at t = 0 [N m].
        peak_abs_tau: Largest ``|tau|`` [N m].
        t_peak_abs_tau: When it occurred [s].
        settling_time: First time after which ``|e| < tol`` to the end,
            by tolerance (keys ``"1e-3"``...) [s]; NaN if the last sample
            is outside the tolerance.
        final_abs_e: ``|e|`` at the last sample [rad].
        final_abs_de: ``|de|`` at the last sample [rad/s].
        rms_e: Root mean square of e [rad].
        rms_tau: Root mean square of tau [N m].
        tau_rms_second_difference: RMS of tau's second difference [N m].
        saturation_fraction: Fraction of samples clipped, in [0, 1], or
            None when the rollout was simulated without saturation.
    """

    tau0: float
    peak_abs_tau: float
    t_peak_abs_tau: float
    settling_time: dict
    final_abs_e: float
    final_abs_de: float
    rms_e: float
    rms_tau: float
    tau_rms_second_difference: float
    saturation_fraction: float | None = None

    def settled(self, tol: str) -> bool:
        """Whether the joint settled to the tolerance keyed ``tol``.

        Raises:
            KeyError: If no settling time was computed for ``tol``.
        """
        return not math.isnan(self.settling_time[tol])

    def to_dict(self) -> dict:
        """Return the ``metrics.json`` entry: NaN settling times as None."""
        out = dataclasses.asdict(self)
        out["settling_time"] = {
            k: (None if math.isnan(v) else v)
            for k, v in self.settling_time.items()
        }
        if self.saturation_fraction is None:
            del out["saturation_fraction"]
        return out

    @classmethod
    def from_dict(cls, data: Mapping) -> JointMetrics:
        """Return the record of a ``metrics.json`` entry (None read as NaN)."""
        data = dict(data)
        data["settling_time"] = {
            k: (math.nan if v is None else float(v))
            for k, v in data["settling_time"].items()
        }
        return cls(**data)

    def __getitem__(self, key):
        """Return the JSON value of a figure."""
        return self.to_dict()[key]

    def __iter__(self):
        """Iterate over the figures present."""
        return iter(self.to_dict())

    def __len__(self) -> int:
        """Return the number of figures present."""
        return len(self.to_dict())


__all__ = ["JointMetrics", "UNITS"]
