"""SampledFIDC on a continuous joint: its predictions live on the group."""

from __future__ import annotations

import numpy as np

import finite_time_ctrl as ftc
from finite_time_ctrl.trajectories import Quintic

from ._urdf import arm_urdf, write


def test_sampled_fidc_tracks_a_multi_turn_reference(tmp_path):
    robot = ftc.load_robot(write(tmp_path, arm_urdf(elbow_type="continuous")))
    assert robot.nq != robot.nv
    traj = Quintic(
        robot, robot.neutral(), offset=[0.5, 5 * np.pi], duration=1.5
    )
    q0 = robot.integrate(robot.neutral(), [0.2, -0.2])
    gains = dict(Kp=50.0, Kd=25.0, a1=0.5)
    runs = {
        law.label: ftc.simulate(robot, law, traj, q0, t_final=2.0, dt=1e-3)
        for law in (
            ftc.FIDC(robot, **gains),
            ftc.SampledFIDC(robot, **gains),
        )
    }
    plain, sampled = runs["FIDC"], runs["SD-FIDC"]
    # The reference is extrapolated and the error predicted with the
    # group's integrate/difference: after the motion (t >= 1.5 s) the
    # sampled law is far below plain FIDC's floor, which a plain
    # subtraction of (cos, sin) would not give.
    late = sampled.t >= 1.6
    assert np.abs(sampled.e[late]).max() < 1e-3 * np.abs(plain.e[late]).max()
    np.testing.assert_allclose(
        np.hypot(sampled.q[:, 1], sampled.q[:, 2]), 1.0, atol=1e-12
    )
