"""A per-joint sinusoid about a configuration."""

from __future__ import annotations

import numpy as np

from ..exceptions import TrajectoryError
from ._offset import OffsetTrajectory


class Sinusoid(OffsetTrajectory):
    r"""Per-joint sinusoid about a centre configuration, for any robot.

    .. math:: \delta_i(t) = A_i \sin(\omega_i t + \varphi_i), \quad
              q_d(t) = q_c \oplus \delta(t)

    with :math:`\dot\delta_i = A_i\omega_i\cos(\omega_i t + \varphi_i)` and
    :math:`\ddot\delta_i = -A_i\omega_i^2\sin(\omega_i t + \varphi_i)`
    (see :mod:`~finite_time_ctrl.trajectories._offset` for :math:`\oplus`
    on continuous joints). Defined for every ``t >= 0`` unless
    ``t_end`` is given.

    Args:
        robot: The robot.
        amplitude: :math:`A`, a scalar or shape (nv,) [rad or m].
        frequency: :math:`\omega`, a scalar or shape (nv,) [rad/s].
        phase: :math:`\varphi`, a scalar or shape (nv,) [rad].
        center: :math:`q_c`, shape (nq,); the neutral configuration if
            omitted.
        t_end: End of the interval [s]; ``inf`` by default.

    Raises:
        ShapeError: If a parameter has the wrong shape.
        TrajectoryError: If a parameter is not finite or ``t_end <= 0``.
    """

    def __init__(
        self,
        robot,
        amplitude,
        frequency,
        *,
        phase=0.0,
        center=None,
        t_end=np.inf,
    ):
        """Check and store the parameters."""
        super().__init__(robot, center)
        self.amplitude = self._vector(amplitude, "amplitude")
        self.frequency = self._vector(frequency, "frequency")
        self.phase = self._vector(phase, "phase")
        self.t_start = 0.0
        self.t_end = float(t_end)
        if not self.t_end > 0:
            raise TrajectoryError(f"t_end must be > 0 [s]; got {t_end!r}")

    def _offsets(self, t):
        t = t[:, None]
        A, w = self.amplitude, self.frequency
        arg = w * t + self.phase
        s, c = np.sin(arg), np.cos(arg)
        return A * s, A * w * c, -A * w**2 * s

    def __repr__(self):
        """Show the parameters."""
        return (
            f"Sinusoid(amplitude={self.amplitude.tolist()}, "
            f"frequency={self.frequency.tolist()}, "
            f"phase={self.phase.tolist()}, center={self.base.tolist()})"
        )
