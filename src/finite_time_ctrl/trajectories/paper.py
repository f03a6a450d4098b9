"""The desired trajectory of Section 5, Eq. (16) of [SuZheng2011]_."""

from __future__ import annotations

import numpy as np

from .._checks import real_array
from ..exceptions import ShapeError, TrajectoryError
from .base import Trajectory


class PaperTrajectory(Trajectory):
    r"""Eq. (16): sinusoids switched on smoothly by :math:`1 - e^{-c t^3}`.

    .. math::
        q_{d,i}(t) = A_i \sin(\omega_i t)\,(1 - e^{-c t^3}), \quad
        A = (1.57, 1.2),\ \omega = (2, 3),\ c = 0.05

    with velocity and acceleration by the product rule:
    :math:`f = 1 - E`, :math:`E = e^{-ct^3}`, :math:`f' = 3ct^2E`,
    :math:`f'' = (6ct - 9c^2t^4)E`. Defined for every ``t >= 0``
    (``t_end = inf``); the reference and its derivatives vanish at
    ``t = 0``.

    Beyond the paper, ``center`` shifts the positions by a fixed
    configuration :math:`q_c` (:math:`q_d = q_c + \ldots`), so that the
    same shape runs about the middle of another arm's joint ranges; it is
    zero by default, Eq. (16) itself.

    Args:
        amplitude: :math:`A`, shape (n,) [rad]; (1.57, 1.2) by default.
        frequency: :math:`\omega`, shape (n,) [rad/s].
        c: Switch-on rate [1/s^3].
        center: :math:`q_c`, shape (n,) [rad]; zeros if omitted.
    """

    nq = 2
    nv = 2

    def __init__(
        self, amplitude=(1.57, 1.2), frequency=(2.0, 3.0), c=0.05, center=None
    ):
        """Store the parameters of Eq. (16)."""
        self.amplitude = real_array(amplitude, "amplitude", TrajectoryError)
        self.frequency = real_array(frequency, "frequency", TrajectoryError)
        self.nq = self.nv = self.amplitude.size
        center = np.zeros(self.nq) if center is None else center
        self.center = real_array(center, "center", TrajectoryError)
        for name in ("amplitude", "frequency", "center"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise TrajectoryError(
                    f"PaperTrajectory: {name} must be finite; got "
                    f"{getattr(self, name).tolist()}"
                )
        c_value = real_array(c, "c", TrajectoryError)
        if c_value.ndim != 0 or not (np.isfinite(c_value) and c_value >= 0):
            raise TrajectoryError(
                f"PaperTrajectory: c must be a finite number >= 0 [1/s^3]; "
                f"got c={c!r}"
            )
        self.c = float(c_value)
        for name in ("frequency", "center"):
            if getattr(self, name).shape != self.amplitude.shape:
                raise ShapeError(
                    f"PaperTrajectory: {name} has shape "
                    f"{getattr(self, name).shape} but amplitude has "
                    f"{self.amplitude.shape}; give one value per joint"
                )

    def evaluate(self, t):
        """Return Eq. (16) and its derivatives at times ``t`` (N,)."""
        t = t[:, None]
        A, w, c = self.amplitude, self.frequency, self.c
        E = np.exp(-c * t**3)
        f = 1.0 - E
        df = 3.0 * c * t**2 * E
        ddf = (6.0 * c * t - 9.0 * c**2 * t**4) * E
        wt = w * t
        s, co = np.sin(wt), np.cos(wt)
        q = A * s * f + self.center
        v = A * (w * co * f + s * df)
        a = A * (-(w**2) * s * f + 2.0 * w * co * df + s * ddf)
        return q, v, a

    def __repr__(self):
        """Show the parameters."""
        center = (
            f", center={self.center.tolist()}" if self.center.any() else ""
        )
        return (
            f"PaperTrajectory(amplitude={self.amplitude.tolist()}, "
            f"frequency={self.frequency.tolist()}, c={self.c}{center})"
        )
