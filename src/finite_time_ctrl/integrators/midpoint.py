"""The explicit midpoint method (second-order Runge–Kutta)."""

from __future__ import annotations

from .base import Integrator


class Midpoint(Integrator):
    """Explicit midpoint rule, order 2: one half step, then the full one."""

    name = "midpoint"
    order = 2
    real_stability_bound = 2.0

    def step(self, accel, move, q, v, tau, h):
        """Return (q, v) one midpoint step ``h`` later."""
        hh = 0.5 * h
        v_mid = v + hh * accel(q, v, tau)
        a_mid = accel(move(q, hh * v), v_mid, tau)
        return move(q, h * v_mid), v + h * a_mid
