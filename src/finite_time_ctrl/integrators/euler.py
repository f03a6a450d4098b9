"""The semi-implicit (symplectic) Euler method."""

from __future__ import annotations

from .base import Integrator


class SemiImplicitEuler(Integrator):
    """Semi-implicit Euler, order 1: the velocity first, then the position.

    ``v' = v + h a(q, v)``, ``q' = q + h v'``: what most robotics
    simulators step with (MuJoCo's ``Euler``, Bullet, Gazebo's ODE), one
    acceleration per step.
    """

    name = "euler"
    order = 1
    real_stability_bound = 2.0

    def step(self, accel, move, q, v, tau, h):
        """Return (q, v) one semi-implicit Euler step ``h`` later."""
        v_next = v + h * accel(q, v, tau)
        return move(q, h * v_next), v_next
