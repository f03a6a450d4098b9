"""Sensors in sequence: each one measures what the previous one gave."""

from __future__ import annotations

from collections.abc import Sequence

from .._composite import Composite
from .base import Measurement, Sensor


class SensorChain(Composite, Sensor):
    """Several sensor stages applied in order.

    The first reads the plant's state; each following one transforms the
    measurement of the one before, e.g. ``SensorChain([Quantization(arm,
    counts=4096), Noise(arm, q_noise=1e-4), VelocityFromPositions(arm,
    cutoff=50)])``. Its state is the tuple of its stages' states.

    Args:
        stages: The sensor stages, at least one, all on one robot.

    Raises:
        SettingError: If ``stages`` is empty or not all sensors.
        ShapeError: If their robots differ in size.
    """

    def __init__(self, stages: Sequence[Sensor]):
        """Check and keep the stages (see the class docstring)."""
        self._keep_stages(stages, Sensor)

    def measure(self, q, v, state, *, t, dt):
        """Measure through every stage in order."""
        new = []
        for stage, s in zip(self.stages, state):
            (q, v), s = stage.measure(q, v, s, t=t, dt=dt)
            new.append(s)
        return Measurement(q, v), tuple(new)

    def gives_velocity(self, given):
        """Fold the stages' rules in order."""
        for stage in self.stages:
            given = stage.gives_velocity(given)
        return given
