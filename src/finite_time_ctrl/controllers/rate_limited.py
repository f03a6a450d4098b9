"""An actuator whose torque cannot change faster than a rate limit."""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import SettingError
from ._wrapper import ControllerWrapper, check_period, period


class TorqueRateLimit(ControllerWrapper):
    r"""Limit the change of torque per period to r T.

    :math:`|\tau_k - \tau_{k-1}| \le r\,T`: the wrapped law's torque is
    clipped to within :math:`r T` of the torque applied at the previous
    step (none at k = 0). The state keeps that torque, so the wrapped law
    is evaluated once more per step, in :meth:`update_state`. Beyond
    [SuZheng2011]_; the loop's effort saturation (``saturate=True``)
    still applies after it.

    Args:
        inner: The wrapped controller.
        rate: The limit r per joint, shape (nv,) or a scalar, > 0
            [N m / s].
        dt: The control period T the loop runs at [s].

    Raises:
        SettingError: If ``rate`` or ``dt`` is outside its range.
    """

    def __init__(self, inner, *, rate, dt):
        """Check the limit (see the class docstring)."""
        super().__init__(inner)
        self.dt = period(dt, "TorqueRateLimit")
        r = np.array(rate, dtype=float)
        if r.ndim == 0:
            r = np.full(self.robot.nv, float(r))
        if r.shape != (self.robot.nv,) or not np.all(r > 0):
            raise SettingError(
                f"TorqueRateLimit: rate must be > 0 [N m / s], a scalar or "
                f"shape ({self.robot.nv},); got rate={rate!r}"
            )
        if not np.all(np.isfinite(r)) and not np.all(r == math.inf):
            raise SettingError(
                f"TorqueRateLimit: rate must not be NaN; got rate={rate!r}"
            )
        r.flags.writeable = False
        self.rate = r

    def _settings(self):
        return {"rate": self.rate.tolist(), "dt": self.dt}

    def init_state(self, n):
        """Return (inner state, no torque applied yet)."""
        return (self.inner.init_state(n), None)

    def torques(self, q, v, q_d, v_d, a_d, state=None):
        """Return the wrapped law's torque, clipped to the rate limit."""
        if state is None:
            state = self.init_state(q.shape[0])
        inner, last = state
        tau = self.inner.torques(q, v, q_d, v_d, a_d, inner)
        if last is None:
            return tau
        step = self.rate * self.dt
        return np.clip(tau, last - step, last + step)

    def update_state(self, state, dt, q, v, q_d, v_d, a_d):
        """Store the torque applied at this step; advance the wrapped law."""
        check_period(dt, self.dt, "TorqueRateLimit")
        inner, _ = state
        applied = self.torques(q, v, q_d, v_d, a_d, state)
        if inner is not None:
            inner = self.inner.update_state(inner, dt, q, v, q_d, v_d, a_d)
        return (inner, applied)
