"""Velocity from measured positions: a filtered finite difference."""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import SettingError
from .base import Measurement, Sensor


class VelocityFromPositions(Sensor):
    r"""The velocity a drive without a tachometer computes from its encoder.

    .. math:: \dot q_{m,k} = \alpha\,\dot q_{m,k-1} + (1 - \alpha)\,
              \frac{q_{m,k} \ominus q_{m,k-1}}{T}, \qquad
              \alpha = e^{-2\pi f_c T}

    a first-order low-pass filter of cutoff :math:`f_c` on the backward
    difference of the positions it receives (:math:`\ominus`:
    :meth:`~finite_time_ctrl.Robot.difference`); ``cutoff=inf`` is the raw
    difference. The velocity it receives is not read, except at k = 0,
    where the filter starts from it (from zero if there is none).
    :math:`\alpha` depends on the period the loop runs at.

    Args:
        robot: The robot.
        cutoff: :math:`f_c` [Hz], > 0 (``math.inf``: no filter).

    Raises:
        SettingError: If ``cutoff`` is not > 0.
    """

    cli_name = "velocity_from_positions"
    #: Its C++ twin in the engine (src/engine/sensors.cpp).
    engine_name = "velocity_from_positions"
    parameter_names = ("cutoff",)

    def __init__(self, robot, cutoff):
        """Check the cutoff (see the class docstring)."""
        super().__init__(robot)
        try:
            cutoff = float(cutoff)
        except (TypeError, ValueError):
            cutoff = math.nan
        if not cutoff > 0:
            raise SettingError(
                f"VelocityFromPositions: cutoff must be > 0 [Hz] (inf: no "
                f"filter); got cutoff={cutoff!r}"
            )
        self.cutoff = cutoff

    def init_state(self, n):
        """Return no previous measurement: (None, None)."""
        return (None, None)

    def measure(self, q, v, state, *, t, dt):
        """Return the positions and their filtered difference."""
        q_prev, v_prev = state
        if q_prev is None:
            v_m = np.zeros((q.shape[0], self.robot.nv)) if v is None else v
        else:
            raw = self.robot.difference(q_prev, q) / dt
            alpha = math.exp(-2.0 * math.pi * self.cutoff * dt)
            v_m = alpha * v_prev + (1.0 - alpha) * raw
        return Measurement(q, v_m), (q, v_m)

    def gives_velocity(self, given):
        """Always a velocity."""
        return True
