"""Quintic point-to-point motion, rest to rest."""

from __future__ import annotations

import math
import numbers

from .._checks import real_array
from ..exceptions import TrajectoryError
from ._offset import OffsetTrajectory


class Quintic(OffsetTrajectory):
    r"""Rest-to-rest quintic from ``q_start`` to ``q_end`` in ``duration``.

    .. math::
        q_d(t) = q_s \oplus s(\tau)\,\Delta, \quad
        s(\tau) = 10\tau^3 - 15\tau^4 + 6\tau^5, \quad
        \tau = (t - t_0) / T

    so position, velocity and acceleration are continuous and velocity and
    acceleration vanish at both ends. :math:`\Delta` is
    ``difference(q_start, q_end)`` (for a continuous joint, the shortest
    turn, at most pi); pass ``offset`` instead of ``q_end`` to turn
    further.

    Args:
        robot: The robot.
        q_start: Start configuration, shape (nq,).
        q_end: End configuration, shape (nq,), or None with ``offset``.
        duration: :math:`T` > 0 [s].
        offset: :math:`\Delta`, shape (nv,) [rad or m], instead of
            ``q_end``.
        t_start: :math:`t_0` [s].

    Raises:
        ShapeError: If a configuration or the offset has the wrong shape.
        TrajectoryError: If ``duration`` is not > 0, or both or neither of
            ``q_end`` and ``offset`` are given.
    """

    def __init__(
        self,
        robot,
        q_start,
        q_end=None,
        *,
        duration,
        offset=None,
        t_start=0.0,
    ):
        """Check and store the parameters."""
        super().__init__(robot, q_start)
        if (q_end is None) == (offset is None):
            raise TrajectoryError("give exactly one of q_end and offset")
        if offset is None:
            q_end = real_array(q_end, "q_end", TrajectoryError)
            robot.configuration_vector(q_end, "q_end")
            offset = robot.difference(self.base, q_end)
        self.offset = self._vector(offset, "offset")
        if not (_real(duration) and math.isfinite(duration) and duration > 0):
            raise TrajectoryError(
                f"duration must be a finite number > 0 [s]; got {duration!r}"
            )
        if not (_real(t_start) and math.isfinite(t_start + duration)):
            raise TrajectoryError(
                f"t_start and t_start + duration must be finite numbers "
                f"[s]; got t_start={t_start!r}, duration={duration!r}"
            )
        self.duration = float(duration)
        self.t_start = float(t_start)
        self.t_end = self.t_start + self.duration

    def _offsets(self, t):
        T = self.duration
        tau = ((t - self.t_start) / T)[:, None]
        s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
        ds = 30.0 * tau**2 * (1.0 - tau) ** 2 / T
        dds = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * tau**2) / T**2
        return s * self.offset, ds * self.offset, dds * self.offset

    def __repr__(self):
        """Show the parameters."""
        return (
            f"Quintic(q_start={self.base.tolist()}, "
            f"offset={self.offset.tolist()}, duration={self.duration}, "
            f"t_start={self.t_start})"
        )


def _real(x) -> bool:
    """Whether ``x`` is a real number (a bool is not)."""
    return isinstance(x, numbers.Real) and not isinstance(x, bool)
