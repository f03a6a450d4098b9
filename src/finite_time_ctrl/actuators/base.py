"""The actuator stage: what becomes of the law's torque on its way in."""

from __future__ import annotations

import abc

from ..stage import Stage


class Actuator(Stage):
    r"""An actuator stage: the commanded torque in, the applied torque out.

    Beyond [SuZheng2011]_, whose torque reaches the joints as computed.
    Implementers follow the rules of :mod:`finite_time_ctrl.stage`, and:

    1. :meth:`apply` takes the torque (N, nv) [N m] of this control
       instant, the stage's state and the keywords ``t``, ``dt``; it
       returns the torque passed on, held over the period, and the new
       state. The law is evaluated once per period: what an actuator
       remembers (past torques) is in its state.
    2. A chain of actuators (:class:`~finite_time_ctrl.actuators.
       ActuatorChain`) passes each one's output to the next; the loop's
       ``saturate=True`` appends :class:`~finite_time_ctrl.actuators.
       Saturation` at the end.
    """

    stage_kind = "actuator"

    @abc.abstractmethod
    def apply(self, tau, state, *, t, dt):
        """Return the applied torques (N, nv) and the new state.

        Args:
            tau: The incoming torques, shape (N, nv) [N m].
            state: The stage's state (:meth:`init_state`).
            t: The time of the control instant [s].
            dt: The control period [s].
        """
