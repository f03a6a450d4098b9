"""A late actuator: the torque applied d control periods late."""

from __future__ import annotations

from .._checks import integer_at_least_one
from ._wrapper import ControllerWrapper


class TorqueDelay(ControllerWrapper):
    r"""Apply at t_k the torque the wrapped law computed at t_(k-d).

    :math:`\tau_k = \tau^{\text{inner}}_{\max(k - d, 0)}`: over the first
    d periods the first torque is held. The state keeps the last d
    torques (and the wrapped law's state), so the wrapped law is evaluated
    once more per step, in :meth:`update_state`. Beyond [SuZheng2011]_,
    whose loop has no delay.

    Args:
        inner: The wrapped controller.
        periods: The delay d, an integer >= 1 [control periods].

    Raises:
        SettingError: If ``periods`` is not an integer >= 1.
    """

    def __init__(self, inner, *, periods):
        """Check the delay (see the class docstring)."""
        super().__init__(inner)
        self.periods = integer_at_least_one(periods, "periods", "TorqueDelay")

    def _settings(self):
        return {"periods": self.periods}

    def init_state(self, n):
        """Return (inner state, no torque computed yet)."""
        return (self.inner.init_state(n), ())

    def torques(self, q, v, q_d, v_d, a_d, state=None):
        """Return the torque computed d periods ago (the first one early)."""
        if state is None:
            state = self.init_state(q.shape[0])
        inner, past = state
        if past:
            # The oldest kept: tau_{k-d} once d are kept, tau_0 before.
            return past[0].copy()
        return self.inner.torques(q, v, q_d, v_d, a_d, inner)

    def update_state(self, state, dt, q, v, q_d, v_d, a_d):
        """Store this step's torque; advance the wrapped law."""
        inner, past = state
        tau = self.inner.torques(q, v, q_d, v_d, a_d, inner)
        past = (*past, tau)[-self.periods :]
        if inner is not None:
            inner = self.inner.update_state(inner, dt, q, v, q_d, v_d, a_d)
        return (inner, past)
