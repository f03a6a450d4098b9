"""The contract of a fixed-step integrator of the plant's motion."""

from __future__ import annotations

import abc


class Integrator(abc.ABC):
    r"""One step of :math:`\dot q = v,\ \dot v = a(q, v, \tau)`, held torque.

    Implementers follow these rules:

    1. :attr:`order` is the global order of accuracy: halving the step
       divides the error at a fixed time by :math:`2^{order}`. A test fits
       it for every integrator.
    2. :meth:`step` advances a batch of states (N, nq), (N, nv) by ``h``
       under the torque (N, nv), held over the step. It calls
       ``accel(q, v, tau)`` for the accelerations (N, nv) and
       ``move(q, dv)`` to move configurations along tangent vectors (plain
       addition where nq = nv, the joints' Lie groups otherwise). It keeps
       no state between calls and returns new arrays.
    """

    #: Name accepted by :func:`~finite_time_ctrl.integrators.get`.
    name: str = ""
    #: Global order of accuracy.
    order: int = 0
    #: Largest ``h * lambda`` for which a decay ``dv/dt = -lambda v`` stays
    #: stable (the method's stability interval on the negative real axis).
    real_stability_bound: float = 0.0

    @abc.abstractmethod
    def step(self, accel, move, q, v, tau, h):
        """Return (q, v) one step ``h`` [s] later, shapes (N, nq), (N, nv)."""

    def __repr__(self) -> str:
        """Show the integrator's name."""
        return f"{type(self).__name__}()"
