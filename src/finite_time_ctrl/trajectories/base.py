"""The trajectory contract: a reference with analytic derivatives."""

from __future__ import annotations

import abc
from typing import NamedTuple

import numpy as np


class Reference(NamedTuple):
    """A desired state: position, velocity and acceleration.

    For one time ``q`` has shape (nq,) and ``v``, ``a`` shape (nv,); for a
    vector of N times each gains a leading axis of length N.
    """

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray


class Trajectory(abc.ABC):
    """A desired motion over ``[t_start, t_end]``, with its derivatives.

    Implementers follow these rules:

    1. Set ``nq``, ``nv``, ``t_start`` and ``t_end`` (``t_end`` may be
       ``inf``).
    2. Implement :meth:`evaluate` for a 1-D array of times inside the
       interval, returning positions (N, nq), velocities (N, nv) and
       accelerations (N, nv) computed analytically, not by finite
       differences. The reference stage of the loop calls :meth:`sample`,
       which holds the end points outside the interval.

    Outside the interval a trajectory holds its end point: before
    ``t_start`` the reference is ``q(t_start)`` and after ``t_end`` it is
    ``q(t_end)``, both with zero velocity and acceleration.
    """

    nq: int
    nv: int
    t_start: float = 0.0
    t_end: float = np.inf

    def __call__(self, t: float) -> Reference:
        """Return the reference at time ``t`` [s], shapes (nq,), (nv,), (nv,).

        Args:
            t: Time [s]. Outside ``[t_start, t_end]`` the end point is held.
        """
        q, v, a = self.sample(np.array([float(t)]))
        return Reference(q[0], v[0], a[0])

    def sample(self, t) -> Reference:
        """Return the reference at many times, shapes (N, nq), (N, nv) x 2.

        Args:
            t: Times [s], shape (N,).
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        inside = (t >= self.t_start) & (t <= self.t_end)
        if np.all(inside):
            return Reference(*self.evaluate(t))
        tc = np.clip(t, self.t_start, self.t_end)
        q, v, a = self.evaluate(tc)
        v = np.where(inside[:, None], v, 0.0)
        a = np.where(inside[:, None], a, 0.0)
        return Reference(q, v, a)

    @abc.abstractmethod
    def evaluate(self, t: np.ndarray):
        """Return (q, v, a) at times inside the interval, shape (N, ·)."""
