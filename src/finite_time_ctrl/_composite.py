"""Stages of one kind in sequence: what a chain of them shares.

A :class:`~finite_time_ctrl.sensors.SensorChain`, an
:class:`~finite_time_ctrl.actuators.ActuatorChain` and a
:class:`~finite_time_ctrl.disturbances.DisturbanceSum` hold stages of
their kind; their state is the tuple of their stages' states, and each
stage is checked at the period. Only how the outputs combine is theirs.
"""

from __future__ import annotations

from collections.abc import Sequence

from .exceptions import SettingError


class Composite:
    """A mixin for a stage made of stages of its own kind.

    The class it is mixed into (before the stage base) calls
    :meth:`_keep_stages` in ``__init__``.
    """

    parameter_names = ("stages",)

    def _keep_stages(self, stages: Sequence, kind: type):
        """Check and keep the stages; build the stage on the first's robot.

        Raises:
            SettingError: If ``stages`` is empty or not all of ``kind``.
        """
        stages = tuple(stages)
        if not stages or not all(isinstance(s, kind) for s in stages):
            raise SettingError(
                f"{type(self).__name__} takes one or more "
                f"{kind.__name__} stages; got "
                f"{[type(s).__name__ for s in stages]}"
            )
        super().__init__(stages[0].robot)
        self.stages = stages

    def init_state(self, n):
        """Return the tuple of the stages' initial states."""
        return tuple(s.init_state(n) for s in self.stages)

    def check_period(self, dt):
        """Check every stage at the period."""
        for s in self.stages:
            s.check_period(dt)
