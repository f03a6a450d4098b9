"""The classical fourth-order Runge–Kutta method."""

from __future__ import annotations

from .base import Integrator


class RK4(Integrator):
    """Classical Runge–Kutta of order 4 (the textbook tableau).

    Each stage's configuration is ``move(q, c h v_i)`` from the start of
    the step, so that on a Lie group it stays on the group.
    """

    name = "rk4"
    order = 4
    real_stability_bound = 2.78

    def step(self, accel, move, q, v, tau, h):
        """Return (q, v) one RK4 step ``h`` later."""
        hh = 0.5 * h
        a1 = accel(q, v, tau)
        v2 = v + hh * a1
        a2 = accel(move(q, hh * v), v2, tau)
        v3 = v + hh * a2
        a3 = accel(move(q, hh * v2), v3, tau)
        v4 = v + h * a3
        a4 = accel(move(q, h * v3), v4, tau)
        h6 = h / 6.0
        q_next = move(q, h6 * (v + 2.0 * (v2 + v3) + v4))
        v_next = v + h6 * (a1 + 2.0 * (a2 + a3) + a4)
        return q_next, v_next
