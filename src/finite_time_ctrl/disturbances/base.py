"""The disturbance stage: torques that act in the plant, not in the law."""

from __future__ import annotations

import abc

from ..stage import Stage


class Disturbance(Stage):
    r"""A torque :math:`d` the plant feels beside the applied one.

    :math:`M\ddot q + C\dot q + D\dot q + g = \tau + d`: an unmodelled load,
    a contact, torque ripple referred to the joint. The loop samples it at
    each control instant and holds it over the period with the torque; it
    is not in ``Rollout.tau`` (the applied torque) and no saturation clips
    it. Beyond [SuZheng2011]_, whose model has no disturbance. Implementers
    follow the rules of :mod:`finite_time_ctrl.stage`, and:

    1. :meth:`torque` takes the plant's configurations ``q`` (N, nq) and
       velocities ``v`` (N, nv), the stage's state and the keywords ``t``,
       ``dt``, and returns the torques, (N, nv) or (nv,) for every member
       alike [N m], and the new state.
    """

    stage_kind = "disturbance"

    @abc.abstractmethod
    def torque(self, q, v, state, *, t, dt):
        """Return the disturbance torques and the new state.

        Args:
            q: The plant's configurations, shape (N, nq).
            v: The plant's velocities, shape (N, nv).
            state: The stage's state (:meth:`init_state`).
            t: The time of the control instant [s].
            dt: The control period [s].
        """
