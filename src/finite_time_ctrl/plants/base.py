"""The Plant protocol: what the sampled-data loop needs of a plant."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Plant(Protocol):
    """A simulated system the loop drives with a held torque.

    Required:

    - ``nq``, ``nv``: the sizes of the configuration and velocity.
    - ``step(q, v, tau, dt)``: advance a batch of states, ``q`` (N, nq)
      and ``v`` (N, nv), by ``dt`` [s] under the torque ``tau`` (N, nv)
      held over the period; return the new ``(q, v)`` as new arrays. A
      member whose step fails gets a non-finite row; the loop stops that
      member and reports it.

    Optional, used when present:

    - ``robot``: a :class:`~finite_time_ctrl.Robot` describing the plant,
      for joint names in messages, effort limits (``saturate=True``),
      position and velocity limits (``check_limits``) and the viewer.
      Without it the controller's robot stands in.
    - ``diagnose(q, v, tau, dt)``: for one member whose step failed (rows
      of shape (1, ·)), return why in words, or ``None`` for "the state
      diverged".

    Any class with these members is a plant; it need not inherit from
    anything (``isinstance(obj, Plant)`` checks the required members).
    """

    nq: int
    nv: int

    def step(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return the states one period ``dt`` later (see the class)."""
        ...
