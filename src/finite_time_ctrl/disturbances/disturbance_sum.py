"""Several disturbances at once: their torques add."""

from __future__ import annotations

from collections.abc import Sequence

from .._composite import Composite
from .base import Disturbance


class DisturbanceSum(Composite, Disturbance):
    """The sum of several disturbance stages' torques.

    Args:
        stages: The disturbances, at least one, all on one robot.

    Raises:
        SettingError: If ``stages`` is empty or not all disturbances.
    """

    def __init__(self, stages: Sequence[Disturbance]):
        """Check and keep the stages (see the class docstring)."""
        self._keep_stages(stages, Disturbance)

    def torque(self, q, v, state, *, t, dt):
        """Return the sum of the stages' torques."""
        total, new = 0.0, []
        for stage, s in zip(self.stages, state):
            d, s = stage.torque(q, v, s, t=t, dt=dt)
            total = total + d
            new.append(s)
        return total, tuple(new)
