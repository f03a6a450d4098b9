"""How far a frame is from a Cartesian target along a rollout."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import kinematics as kin


class FrameErrors(NamedTuple):
    r"""A frame's distance from its target at the samples of a rollout.

    ``t`` holds the sample times, shape (N,) [s]; ``position`` the position
    error :math:`p - p_d` in the world frame, (N, 3) [m]; ``orientation``
    the orientation error :math:`\log_3(R_d^T R)` in the frame, (N, 3)
    [rad].
    """

    t: np.ndarray
    position: np.ndarray
    orientation: np.ndarray

    @property
    def position_norm(self) -> np.ndarray:
        """Distance from the target, shape (N,) [m]."""
        return np.linalg.norm(self.position, axis=1)

    @property
    def orientation_norm(self) -> np.ndarray:
        """Angle to the target's orientation, shape (N,) [rad]."""
        return np.linalg.norm(self.orientation, axis=1)


def frame_errors(rollout, robot, frame: str, path=None) -> FrameErrors:
    """Return the frame's pose error along ``rollout``.

    Args:
        rollout: A :class:`~finite_time_ctrl.Rollout` of ``robot``.
        robot: The robot it was simulated on.
        frame: The frame's name.
        path: The :class:`~finite_time_ctrl.cartesian.PosePath` to compare
            with; if omitted, the frame's pose at the rollout's reference
            ``q_d`` (the joint reference the IK made of the path).

    Raises:
        ModelError: If the robot has no such frame.
    """
    p, R = kin.poses(robot, frame, rollout.q)
    if path is None:
        p_d, R_d = kin.poses(robot, frame, rollout.q_d)
    else:
        p_d, R_d = path.sample(rollout.t)
    return FrameErrors(
        np.asarray(rollout.t, float), p - p_d, kin.rotation_errors(R_d, R)
    )
