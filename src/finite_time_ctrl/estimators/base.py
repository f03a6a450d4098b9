"""The estimator stage: the state the law acts on, from measurements."""

from __future__ import annotations

import abc
from typing import NamedTuple

import numpy as np

from ..stage import Stage


class Estimate(NamedTuple):
    r"""What the estimator gives the law at one control instant.

    ``q`` (N, nq) and ``v`` (N, nv) are the estimated state; ``w`` (N, nv)
    an estimated lumped acceleration disturbance [rad/s^2] (the plant
    moves as :math:`\ddot q = u + w` under the commanded acceleration u),
    or None where the estimator does not estimate one.
    """

    q: np.ndarray
    v: np.ndarray
    w: np.ndarray | None = None


class Estimator(Stage):
    r"""An estimator stage: a measurement in, the law's state estimate out.

    Beyond [SuZheng2011]_, whose law reads the exact state. Implementers
    follow the rules of :mod:`finite_time_ctrl.stage`, and:

    1. :meth:`estimate` takes the :class:`~finite_time_ctrl.sensors.
       Measurement` of this instant, the torque the law commanded over the
       previous period (N, nv) [N m] (None at the first instant), the
       stage's state and the keywords ``t``, ``dt``; it returns an
       :class:`Estimate` and the new state. The actuator stages that follow
       the law (saturation, delay, rate limit) are not known to it: what
       they change is part of what a disturbance channel estimates.
    2. :attr:`needs_velocity` says whether it reads measured velocities;
       the loop refuses a pipeline whose sensors do not give them to one
       that does.
    3. :attr:`estimates_disturbance` says whether its estimates carry ``w``;
       the loop then requires a law that compensates it
       (:attr:`~finite_time_ctrl.Controller.compensates_disturbance`).
    """

    stage_kind = "estimator"
    #: Whether :meth:`estimate` reads the measured velocity.
    needs_velocity: bool = True
    #: Whether the estimates carry a disturbance ``w``.
    estimates_disturbance: bool = False

    @abc.abstractmethod
    def estimate(self, y, tau, state, *, t, dt) -> tuple[Estimate, object]:
        """Return the estimate of a batch and the new state.

        Args:
            y: The :class:`~finite_time_ctrl.sensors.Measurement`.
            tau: The law's torque over the previous period, (N, nv), or
                None at the first instant.
            state: The stage's state (:meth:`init_state`).
            t: The time of the control instant [s].
            dt: The control period [s].
        """
