"""Actuators in sequence: each one acts on what the previous one put out."""

from __future__ import annotations

from collections.abc import Sequence

from .._composite import Composite
from .base import Actuator


class ActuatorChain(Composite, Actuator):
    """Several actuator stages applied in order.

    e.g. ``ActuatorChain([TorqueDelay(arm, periods=2),
    TorqueRateLimit(arm, rate=1e3), Saturation(arm)])``. Its state is the
    tuple of its stages' states.

    Args:
        stages: The actuator stages, at least one, all on one robot.

    Raises:
        SettingError: If ``stages`` is empty or not all actuators.
    """

    def __init__(self, stages: Sequence[Actuator]):
        """Check and keep the stages (see the class docstring)."""
        self._keep_stages(stages, Actuator)

    def apply(self, tau, state, *, t, dt):
        """Apply every stage in order."""
        new = []
        for stage, s in zip(self.stages, state):
            tau, s = stage.apply(tau, s, t=t, dt=dt)
            new.append(s)
        return tau, tuple(new)
