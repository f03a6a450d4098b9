"""The sensor stage: what the controller measures of the plant's state."""

from __future__ import annotations

import abc
from typing import NamedTuple

import numpy as np

from ..stage import Stage


class Measurement(NamedTuple):
    """What the sensors give the estimator at one control instant.

    ``q`` (N, nq) are measured configurations; ``v`` (N, nv) measured
    velocities, or None where the sensors measure positions only.
    """

    q: np.ndarray
    v: np.ndarray | None


class Sensor(Stage):
    r"""A sensor stage: the plant's true state in, a measurement out.

    The first sensor of a loop reads the plant's state; a chain of sensors
    (:class:`~finite_time_ctrl.sensors.SensorChain`) passes each one's
    measurement to the next. Beyond [SuZheng2011]_, which assumes exact
    measurements. Implementers follow the rules of
    :mod:`finite_time_ctrl.stage`, and:

    1. :meth:`measure` takes configurations ``q`` (N, nq), velocities
       ``v`` (N, nv) or None, the stage's state and the keywords ``t``,
       ``dt``; it returns a :class:`Measurement` and the new state.
    2. Configurations are points of the robot's configuration manifold:
       what changes them moves them along tangent vectors with
       :meth:`~finite_time_ctrl.Robot.integrate` and compares them with
       :meth:`~finite_time_ctrl.Robot.difference` (a continuous joint
       stores (cos, sin), which noise added to the coordinates would take
       off the unit circle). Velocities live in the tangent space.
    3. :meth:`gives_velocity` says whether the output carries velocities,
       given whether the input does; the loop refuses a pipeline whose
       estimator needs velocities the sensors do not give.
    """

    stage_kind = "sensor"

    @abc.abstractmethod
    def measure(self, q, v, state, *, t, dt) -> tuple[Measurement, object]:
        """Return the measurement of a batch and the new state.

        Args:
            q: Configurations, shape (N, nq).
            v: Velocities, shape (N, nv), or None (not measured upstream).
            state: The stage's state (:meth:`init_state`).
            t: The time of the control instant [s].
            dt: The control period [s].
        """

    def gives_velocity(self, given: bool) -> bool:
        """Whether the output has velocities when the input ``given`` does.

        Args:
            given: Whether the input carries velocities.
        """
        return given
