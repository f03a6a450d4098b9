r"""Trajectories stated as tangent offsets about a base configuration.

A reference for any fixed-base robot is written as an offset
:math:`\\delta(t) \\in \\mathbb{R}^{nv}` about a base configuration
:math:`q_0`:

.. math:: q_d(t) = q_0 \\oplus \\delta(t), \\quad
          \\dot q_d = \\dot\\delta, \\quad \\ddot q_d = \\ddot\\delta

where :math:`\\oplus` is Pinocchio's ``integrate``. For revolute and
prismatic joints it is ``q0 + delta``; for a continuous joint (q stored as
(cos, sin)) it rotates by ``delta`` radians, so a continuous joint's offset
is an angle that may exceed pi, and its velocity is exactly
:math:`\\dot\\delta` because rotations of the plane commute. Joints with
more than one velocity (spherical) do not commute: they are refused.
"""

from __future__ import annotations

import abc

import numpy as np
import pinocchio as pin

from .._checks import real_array
from ..exceptions import ShapeError, TrajectoryError
from .base import Trajectory


class OffsetTrajectory(Trajectory):
    """Base of the trajectories for any robot: ``q_d = base (+) delta(t)``.

    Subclasses implement :meth:`_offsets`, returning the offset and its two
    time derivatives analytically, each of shape (N, nv).
    """

    def __init__(self, robot, base=None):
        """Keep the robot's sizes and the base configuration.

        Args:
            robot: A :class:`~finite_time_ctrl.Robot`.
            base: Base configuration, shape (nq,); neutral if omitted.

        Raises:
            ShapeError: If ``base`` does not have shape (nq,).
            TrajectoryError: If the robot has a joint with several
                velocities (spherical), for which offsets do not commute.
        """
        model = robot.model
        for i in range(1, model.njoints):
            if model.joints[i].nv > 1:
                raise TrajectoryError(
                    f"joint {model.names[i]!r} has nv={model.joints[i].nv}: "
                    f"offset trajectories support joints with one velocity "
                    f"(revolute, prismatic, continuous) only"
                )
        self.nq, self.nv = robot.nq, robot.nv
        self._model = model
        self._euclidean = robot.is_euclidean
        if base is None:
            base = robot.neutral()
        base = real_array(base, "the base configuration", TrajectoryError)
        if base.shape != (self.nq,):
            raise ShapeError(
                f"the base configuration has shape {base.shape} but the "
                f"robot has nq={self.nq}; expected shape ({self.nq},)"
            )
        self.base = base.copy()

    def _vector(self, x, name) -> np.ndarray:
        """Return ``x`` broadcast to shape (nv,), checking the shape."""
        arr = real_array(x, name, TrajectoryError)
        if arr.ndim == 0:
            arr = np.full(self.nv, float(arr))
        if arr.shape != (self.nv,):
            raise ShapeError(
                f"{name} has shape {arr.shape} but the robot has "
                f"nv={self.nv}; expected a scalar or shape ({self.nv},)"
            )
        if not np.all(np.isfinite(arr)):
            raise TrajectoryError(f"{name} must be finite; got {arr.tolist()}")
        return arr

    def _configurations(self, delta) -> np.ndarray:
        if self._euclidean:
            return self.base + delta
        return np.array(
            [pin.integrate(self._model, self.base, d) for d in delta]
        ).reshape(len(delta), self.nq)

    def evaluate(self, t):
        delta, ddelta, dddelta = self._offsets(t)
        return self._configurations(delta), ddelta, dddelta

    @abc.abstractmethod
    def _offsets(self, t: np.ndarray):
        """Return (delta, d delta/dt, d2 delta/dt2), each (N, nv)."""


def offsets_between(robot, configurations) -> np.ndarray:
    """Return the offsets of configurations from the first, shape (K, nv).

    Successive configurations are joined by the shortest tangent step
    (``difference``), and the steps are summed, so a continuous joint can
    turn several times if consecutive samples are less than pi apart.

    Args:
        robot: The robot.
        configurations: Shape (K, nq).
    """
    q = np.asarray(configurations, dtype=float)
    if robot.is_euclidean:
        return q - q[0]
    steps = [
        pin.difference(robot.model, q[k - 1], q[k]) for k in range(1, len(q))
    ]
    out = np.zeros((len(q), robot.nv))
    if steps:
        out[1:] = np.cumsum(np.array(steps), axis=0)
    return out
