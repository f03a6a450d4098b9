"""Encoder quantization: joint angles read to a whole number of counts."""

from __future__ import annotations

import math
import numbers

import numpy as np

from ..exceptions import SettingError
from .base import Measurement, Sensor

_WHERE = "Quantization"


class Quantization(Sensor):
    r"""Joint positions rounded to the encoder's resolution.

    .. math:: \theta_m = s\,\mathrm{round}(\theta / s), \qquad
              s = 2\pi / \text{counts}

    per joint, where :math:`\theta` is the joint's coordinate on its
    manifold measured from the robot's neutral configuration
    (:meth:`~finite_time_ctrl.Robot.difference` from
    :meth:`~finite_time_ctrl.Robot.neutral`): the angle of a revolute joint
    and of a continuous one alike, so a continuous joint's (cos, sin) stays
    on the unit circle. Velocities pass unchanged.

    Args:
        robot: The robot.
        counts: Counts per revolution, an integer >= 1 or one per joint
            (for a prismatic joint the resolution is then
            :math:`2\pi/\text{counts}` metres; give ``step`` instead).
        step: The resolution per joint [rad or m], > 0, instead of
            ``counts``.

    Raises:
        SettingError: If neither or both of ``counts`` and ``step`` are
            given, or a value is out of range.
    """

    cli_name = "quantization"
    #: Its C++ twin in the engine (src/engine/sensors.cpp).
    engine_name = "quantization"
    parameter_names = ("step",)

    def __init__(self, robot, counts=None, *, step=None):
        """Check the resolution (see the class docstring)."""
        super().__init__(robot)
        nv = robot.nv
        if (counts is None) == (step is None):
            raise SettingError(
                f"{_WHERE}: give counts (per revolution) or step (the "
                f"resolution [rad or m]), one of them; got counts={counts!r}, "
                f"step={step!r}"
            )
        if counts is not None:
            try:
                c = np.broadcast_to(np.asarray(counts, dtype=object), (nv,))
            except ValueError:
                c = [None]
            if (
                not all(
                    isinstance(x, numbers.Real)
                    and not isinstance(x, bool)
                    and float(x).is_integer()
                    and x >= 1
                    for x in c
                )
                or np.ndim(counts) > 1
            ):
                raise SettingError(
                    f"{_WHERE}: counts must be an integer >= 1 (per "
                    f"revolution) or {nv} of them; got counts={counts!r}"
                )
            step = 2.0 * math.pi / np.array(c, dtype=float)
        s = np.array(np.broadcast_to(np.asarray(step, float), (nv,)))
        if not np.all(np.isfinite(s) & (s > 0)):
            raise SettingError(
                f"{_WHERE}: step must be finite and > 0 [rad or m] on every "
                f"joint; got step={step!r}"
            )
        s.flags.writeable = False
        self.step = s
        self._zero = robot.neutral()

    def measure(self, q, v, state, *, t, dt):
        """Return the quantized configuration and the velocity."""
        s, r = self.step, self.robot
        theta = r.difference(self._zero, q)
        q_m = r.integrate(self._zero, s * np.round(theta / s))
        return Measurement(q_m, v), state
