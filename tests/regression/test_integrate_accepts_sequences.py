"""Robot.integrate on a non-Euclidean robot accepted only NumPy arrays.

``Robot.integrate(q, [0.2, -0.2])`` on a robot with a continuous joint
raised Boost.Python's ArgumentError from inside Pinocchio, while
``difference`` and the Euclidean branch accepted lists.
"""

from __future__ import annotations

import numpy as np

import finite_time_ctrl as ftc


def test_integrate_accepts_lists_on_a_continuous_joint_robot():
    robot = ftc.load_robot("double_pendulum_continuous")
    q = robot.integrate(list(robot.neutral()), [0.2, -0.2])
    np.testing.assert_allclose(
        q,
        [np.cos(0.2), np.sin(0.2), np.cos(-0.2), np.sin(-0.2)],
        atol=1e-15,
    )
