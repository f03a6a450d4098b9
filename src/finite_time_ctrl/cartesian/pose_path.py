"""The contract of a Cartesian target: a frame's pose over an interval."""

from __future__ import annotations

import abc
from typing import NamedTuple

import numpy as np


class Poses(NamedTuple):
    """Poses of a frame at N times.

    ``position`` holds the origins in the world frame, shape (N, 3) [m];
    ``rotation`` the orientations (frame to world), shape (N, 3, 3).
    """

    position: np.ndarray
    rotation: np.ndarray


class PosePath(abc.ABC):
    """A timed path of poses for a frame over ``[t_start, t_end]``.

    A pose target is the path of one pose held (:meth:`hold`). The
    differential IK (:func:`~finite_time_ctrl.cartesian.joint_reference`)
    turns a path into a joint reference; the error figures
    (:func:`~finite_time_ctrl.cartesian.frame_errors`) compare a rollout's
    frame with it. Implementers follow these rules:

    1. Set ``t_start`` and ``t_end`` [s] (``t_end`` may be ``inf``).
    2. Implement :meth:`evaluate` for a 1-D array of times inside the
       interval, returning :class:`Poses`; the pose must be twice
       differentiable in time (the reference's acceleration is its second
       derivative).

    Outside the interval the path holds its end pose, as a joint
    trajectory does.
    """

    t_start: float = 0.0
    t_end: float = np.inf

    def sample(self, t) -> Poses:
        """Return the poses at times ``t`` [s], shape (N,); ends held."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return self.evaluate(np.clip(t, self.t_start, self.t_end))

    def __call__(self, t: float) -> Poses:
        """Return the pose at one time: shapes (3,) and (3, 3)."""
        p, R = self.sample(np.array([float(t)]))
        return Poses(p[0], R[0])

    @abc.abstractmethod
    def evaluate(self, t: np.ndarray) -> Poses:
        """Return the poses at times inside the interval, shape (N, ·)."""

    @staticmethod
    def hold(position, rotation=None, *, duration=np.inf) -> PosePath:
        """Return a pose target: one pose held from t = 0.

        Args:
            position: The frame's origin, shape (3,) [m].
            rotation: Its orientation (3, 3); identity if omitted.
            duration: The path's end [s] (the pose is held after it too).
        """
        from .pose_samples import PoseSamples

        p = np.asarray(position, dtype=float).reshape(3)
        R = np.eye(3) if rotation is None else np.asarray(rotation, float)
        end = 1.0 if not np.isfinite(duration) else float(duration)
        return PoseSamples([0.0, end], [p, p], [R, R])
