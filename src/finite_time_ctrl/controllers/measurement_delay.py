"""A late sensor: the law sees the joint state of d control periods ago."""

from __future__ import annotations

from .._checks import integer_at_least_one
from ._wrapper import ControllerWrapper


class MeasurementDelay(ControllerWrapper):
    r"""The wrapped law sees at t_k the state measured at t_(k-d).

    :math:`\tau_k = \tau^{\text{inner}}(q_{\max(k-d, 0)}, \dot
    q_{\max(k-d, 0)}, q_d(t_k), \dot q_d(t_k), \ddot q_d(t_k))`: the
    measurement (position and velocity) is d periods old, the reference
    is the current one (the controller knows the time). Over the first d
    periods the first measurement is held. The wrapped law's own state
    advances on what it saw. The state keeps the last d measurements.
    Beyond [SuZheng2011]_, whose loop has no delay; compare
    :class:`~finite_time_ctrl.controllers.TorqueDelay`, which delays the
    torque instead (the two differ in which reference the law pairs with
    the late state).

    Args:
        inner: The wrapped controller.
        periods: The delay d, an integer >= 1 [control periods].

    Raises:
        SettingError: If ``periods`` is not an integer >= 1.
    """

    def __init__(self, inner, *, periods):
        """Check the delay (see the class docstring)."""
        super().__init__(inner)
        self.periods = integer_at_least_one(
            periods, "periods", "MeasurementDelay"
        )

    def _settings(self):
        return {"periods": self.periods}

    def init_state(self, n):
        """Return (inner state, no measurement kept yet)."""
        return (self.inner.init_state(n), ())

    @staticmethod
    def seen(q, v, past):
        """Return the ``(q, v)`` the law sees: the oldest kept, else now."""
        return past[0] if past else (q, v)

    def torques(self, q, v, q_d, v_d, a_d, state=None):
        """Return the wrapped law's torques at the delayed measurement."""
        if state is None:
            state = self.init_state(q.shape[0])
        inner, past = state
        q_m, v_m = self.seen(q, v, past)
        return self.inner.torques(q_m, v_m, q_d, v_d, a_d, inner)

    def update_state(self, state, dt, q, v, q_d, v_d, a_d):
        """Keep this step's measurement; advance the wrapped law."""
        inner, past = state
        if inner is not None:
            q_m, v_m = self.seen(q, v, past)
            inner = self.inner.update_state(inner, dt, q_m, v_m, q_d, v_d, a_d)
        past = (*past, (q.copy(), v.copy()))[-self.periods :]
        return (inner, past)
