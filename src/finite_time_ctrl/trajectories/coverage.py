"""Whether a run's horizon meets the samples of a recorded reference.

A reference given as samples (a CSV or ``.npz``, :class:`SampledTrajectory`
and :class:`Spline`) holds its first sample before its first time and its
last after its last time. A file timestamped from t = 1000 s run with
``--t-final 2`` therefore tracked a constant, exited 0 and reported
|e| = 5e-10: the run covered none of the samples. :func:`check_coverage`
refuses a horizon that meets none of the samples and warns when it leaves
them for part of the run.
"""

from __future__ import annotations

import warnings

from ..exceptions import TrajectoryError, TrajectoryWarning


def check_coverage(trajectory, t_final: float, what: str = "") -> None:
    """Check that the run ``[0, t_final]`` meets the samples' times.

    Args:
        trajectory: A trajectory over ``[t_start, t_end]`` [s].
        t_final: The run's duration [s].
        what: Where the samples come from, for messages (a file name).

    Raises:
        TrajectoryError: If ``[0, t_final]`` and ``[t_start, t_end]``
            share at most one instant: the reference would be a constant.

    Warns:
        TrajectoryWarning: If part of the run lies outside the samples,
            saying which part and what the reference does there.
    """
    t0, t1 = float(trajectory.t_start), float(trajectory.t_end)
    source = f"{what}: " if what else ""
    span = f"its samples cover t in [{t0:g}, {t1:g}] s"
    if t0 >= t_final or t1 <= 0.0:
        held = "first" if t0 >= t_final else "last"
        raise TrajectoryError(
            f"{source}{span} but the run is t in [0, {t_final:g}] s: it "
            f"would track none of them (the reference holds its {held} "
            f"sample throughout); shift the times so that they start at 0, "
            f"check their unit (seconds), or change --t-final"
        )
    parts = []
    if t0 > 0.0:
        parts.append(f"holds the first sample over [0, {t0:g}) s")
    if t1 < t_final:
        parts.append(f"holds the last sample over ({t1:g}, {t_final:g}] s")
    if parts:
        warnings.warn(
            f"{source}{span} and the run is t in [0, {t_final:g}] s: the "
            f"reference {' and '.join(parts)}",
            TrajectoryWarning,
            stacklevel=2,
        )
