"""The contract every controller of finite_time_ctrl fulfils."""

from __future__ import annotations

import abc

import numpy as np
import pinocchio as pin

from ..robot import Robot


class Controller(abc.ABC):
    r"""Model-based joint torque controller on a nominal robot.

    Implementers follow these rules:

    1. ``__init__`` takes the nominal :class:`~finite_time_ctrl.Robot` first
       and validates every gain there, raising
       :class:`~finite_time_ctrl.exceptions.GainError` that names the gain,
       the valid set and the value received. The plant a controller drives
       is a separate ``Robot``; the two may differ.
    2. :meth:`compute_torque` is the only abstract method. It reads the
       state ``(q, v)`` and the reference ``(q_d, v_d, a_d)``, all float
       arrays of the robot's sizes, and returns :math:`\tau` of shape (nv,)
       without checking its inputs: it is the control loop's hot path.
       The public :meth:`torque` checks the inputs, then calls it. It must
       not keep state between calls: a sampled-data loop may call it at
       any time.
    3. Tracking errors follow Eq. (5): ``e = q - q_d`` (Pinocchio's
       ``difference(q_d, q)`` for joints whose configuration is not a plain
       coordinate), ``de = v - v_d``.
    4. :attr:`homogeneity_degree`, :attr:`homogeneity_weights` and
       :attr:`finite_time` declare the theory of the nominal error dynamics
       (model exact, continuous time). ``homogeneity_degree`` is ``None``
       where the dynamics is not homogeneous; the tests check each
       declaration against the closed loop built from :meth:`torque`.
    5. ``_gains()`` returns the gains shown by ``repr``.
    """

    #: Homogeneity degree k of the nominal error dynamics, or None.
    homogeneity_degree: float | None = None
    #: Weights (r_position, r_velocity) of that homogeneity, or None.
    homogeneity_weights: tuple[float, float] | None = None
    #: Whether the nominal error dynamics converges in finite time.
    finite_time: bool = False

    def __init__(self, robot: Robot):
        """Keep the nominal robot.

        Args:
            robot: The controller's model of the robot.
        """
        if not isinstance(robot, Robot):
            raise TypeError(
                f"controllers are built on a finite_time_ctrl.Robot; got "
                f"{type(robot).__name__} (use finite_time_ctrl.load_robot)"
            )
        self.robot = robot
        self._model = robot.model
        self._data = robot.data
        # Read once by the hot path of compute_torque: plain subtraction
        # for e where nq == nv.
        self._euclidean = robot.is_euclidean

    def torque(self, q, v, q_d, v_d, a_d) -> np.ndarray:
        """Return the joint torque, shape (nv,), [N m].

        Args:
            q: Measured configuration, shape (nq,).
            v: Measured velocity, shape (nv,) [rad/s or m/s].
            q_d: Desired configuration, shape (nq,).
            v_d: Desired velocity, shape (nv,).
            a_d: Desired acceleration, shape (nv,).

        Raises:
            ShapeError: If an input does not have the robot's size.
        """
        r = self.robot
        return self.compute_torque(
            r._q(q),
            r._v(v, "v"),
            r._vector(q_d, r.nq, "q_d", "nq"),
            r._v(v_d, "v_d"),
            r._v(a_d, "a_d"),
        )

    @abc.abstractmethod
    def compute_torque(self, q, v, q_d, v_d, a_d) -> np.ndarray:
        """Return the joint torque without checking the inputs.

        Same arguments as :meth:`torque`, which must already be float
        arrays of shapes (nq,), (nv,), (nq,), (nv,), (nv,).
        """

    def _position_error(self, q, q_d):
        """Return e of Eq. (5), shape (nv,).

        ``q - q_d`` where nq = nv; Pinocchio's ``difference(q_d, q)`` on the
        joints' Lie groups otherwise (continuous joints store cos/sin).
        """
        if self._euclidean:
            return q - q_d
        return pin.difference(self._model, q_d, q)

    def _errors(self, q, v, q_d, v_d):
        """Return (e, de) of Eq. (5), each of shape (nv,)."""
        return self._position_error(q, q_d), v - v_d

    def _rnea_torque(self, q, v, a_cmd):
        """Return ``rnea(q, v, a_cmd) + D v``: M a_cmd + C v + D v + g."""
        tau = pin.rnea(self._model, self._data, q, v, a_cmd)
        if self.robot._has_damping:
            tau += self.robot.damping * v
        return tau

    def _gains(self) -> dict:
        return {}

    def __repr__(self) -> str:
        """Show the robot and the gains."""
        parts = [f"robot={self.robot.name!r}"]
        for key, val in self._gains().items():
            if isinstance(val, np.ndarray):
                val = np.array2string(val, separator=", ")
            parts.append(f"{key}={val}")
        return f"{type(self).__name__}({', '.join(parts)})"
