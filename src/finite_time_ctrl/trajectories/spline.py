"""A cubic spline through timed waypoints, continuous in acceleration."""

from __future__ import annotations

import numpy as np

from ..exceptions import ShapeError, TrajectoryError
from ._cubic import cubic_evaluate, cubic_moments
from ._offset import OffsetTrajectory, offsets_between

_ENDS = ("rest", "natural")


class Spline(OffsetTrajectory):
    r"""Cubic spline through timed waypoints (C2: acceleration continuous).

    Each joint's offset from the first waypoint is interpolated by a cubic
    spline; its velocity and acceleration are the spline's analytic
    derivatives, and the acceleration is continuous (piecewise linear).
    ``ends="rest"`` (default) starts and stops with zero velocity;
    ``ends="natural"`` has zero acceleration at both ends instead.

    Args:
        robot: The robot.
        times: Waypoint times, strictly increasing, shape (K,), K >= 2
            [s].
        waypoints: Configurations, shape (K, nq). Consecutive waypoints of
            a continuous joint are joined by the shorter turn.
        ends: ``"rest"`` or ``"natural"``.

    Raises:
        ShapeError: If ``waypoints`` is not (K, nq) with K = len(times).
        TrajectoryError: If times are not strictly increasing and finite,
            K < 2, or ``ends`` is unknown.
    """

    def __init__(self, robot, times, waypoints, *, ends="rest"):
        """Check the waypoints and solve for the spline."""
        times = np.asarray(times, dtype=float)
        waypoints = np.asarray(waypoints, dtype=float)
        if times.ndim != 1 or times.size < 2:
            raise TrajectoryError(
                f"times must be a 1-D array of at least 2 times; got shape "
                f"{times.shape}"
            )
        if waypoints.shape != (times.size, robot.nq):
            raise ShapeError(
                f"waypoints has shape {waypoints.shape} but {times.size} "
                f"times and nq={robot.nq} need shape "
                f"({times.size}, {robot.nq})"
            )
        check_samples(times, waypoints, "waypoint")
        if ends not in _ENDS:
            raise TrajectoryError(
                f"ends must be one of {', '.join(_ENDS)}; got {ends!r}"
            )
        super().__init__(robot, waypoints[0])
        self.times = times
        self.ends = ends
        self._y = offsets_between(robot, waypoints)
        zero = np.zeros(self.nv) if ends == "rest" else None
        self._m = cubic_moments(times, self._y, zero, zero)
        self.t_start, self.t_end = float(times[0]), float(times[-1])

    def _offsets(self, t):
        return cubic_evaluate(self.times, self._y, self._m, t)

    def __repr__(self):
        """Show the knots."""
        return (
            f"Spline(K={self.times.size}, t=[{self.t_start}, {self.t_end}], "
            f"ends={self.ends!r})"
        )


def check_samples(times, values, what, lines=None):
    """Raise if sample times are not increasing or a value is not finite.

    Args:
        times: Shape (K,).
        values: Shape (K, n).
        what: Noun for messages ("waypoint", "sample").
        lines: File line of each sample, for messages, or None.
    """
    where = (lambda k: f" (line {lines[k]})") if lines else (lambda k: "")
    for k in range(times.size):
        if not np.isfinite(times[k]) or not np.all(np.isfinite(values[k])):
            raise TrajectoryError(f"{what} {k}{where(k)} is not finite")
        if k and times[k] <= times[k - 1]:
            raise TrajectoryError(
                f"{what} times must be strictly increasing; {what} {k}"
                f"{where(k)} has t={float(times[k])!r} after "
                f"t={float(times[k - 1])!r}"
            )
