"""Continuous and mimic joints track with FIDC on the Lie group."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import finite_time_ctrl as ftc
from finite_time_ctrl.trajectories import Quintic

from ._urdf import arm_urdf, write


def test_continuous_joint_tracks_a_multi_turn_reference(tmp_path):
    robot = ftc.load_robot(write(tmp_path, arm_urdf(elbow_type="continuous")))
    # Two and a half turns of the elbow in 1.5 s, from a 0.2 rad error.
    traj = Quintic(
        robot, robot.neutral(), offset=[0.5, 5 * np.pi], duration=1.5
    )
    q0 = robot.integrate(robot.neutral(), [0.2, -0.2])
    fidc = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    r = ftc.simulate(robot, fidc, traj, q0, t_final=2.0, dt=1e-3)
    # The plant's cos/sin stays on the unit circle (Lie-group RK4): only
    # round-off of 2000 rotations accumulates, ~2000 eps.
    np.testing.assert_allclose(np.hypot(r.q[:, 1], r.q[:, 2]), 1.0, atol=1e-12)
    # The error is the Lie-group difference, not a subtraction of cos/sin.
    k = len(r) // 2
    np.testing.assert_allclose(
        r.e[k], pin.difference(robot.model, r.q_d[k], r.q[k]), atol=1e-15
    )
    # Settled: at the sampling floor of a rest configuration, far below the
    # 0.2 rad initial error (same floor argument as test_robot_names).
    assert np.abs(r.e[-200:]).max() < 1e-6
    # The elbow really turned 2.5 times: angle of its final (cos, sin).
    angle = np.arctan2(r.q[-1, 2], r.q[-1, 1])
    assert abs(angle - np.pi) < 1e-6 or abs(angle + np.pi) < 1e-6


def test_mimic_model_tracks_with_cholesky_forward_dynamics(paper_arm):
    # paper_2dof's rotor is a mimic joint: ABA refuses it, the plant uses a
    # Cholesky solve of CRBA. Check that path against M^-1 (tau - h) and
    # that FIDC tracks through it.
    assert paper_arm.has_mimic
    q, v, tau = np.array([0.3, -0.7]), np.array([0.5, 1.0]), np.ones(2)
    a = paper_arm.forward_dynamics(q, v, tau)
    expected = np.linalg.solve(
        paper_arm.mass_matrix(q), tau - paper_arm.nonlinear_effects(q, v)
    )
    np.testing.assert_allclose(a, expected, rtol=1e-12)
    traj = Quintic(paper_arm, [0.0, 0.0], [1.0, -0.5], duration=1.0)
    fidc = ftc.FIDC(paper_arm, Kp=50.0, Kd=25.0, a1=0.5)
    r = ftc.simulate(paper_arm, fidc, traj, [0.2, 0.2], t_final=2.0, dt=1e-3)
    assert np.abs(r.e[-200:]).max() < 1e-6


def test_panda_mimic_fingers_track():
    robot = ftc.load_robot("panda")
    assert robot.has_mimic and robot.nv == 8
    center = robot.neutral()
    center[3], center[5], center[7] = -1.5, 1.5, 0.02
    traj = Quintic(
        robot, center, offset=np.r_[np.full(7, 0.3), 0.01], duration=1.0
    )
    q0 = robot.integrate(center, np.r_[np.full(7, 0.05), 0.005])
    fidc = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    r = ftc.simulate(
        robot, fidc, traj, q0, t_final=1.5, dt=1e-3, check_limits="error"
    )
    assert np.abs(r.e[-100:]).max() < 1e-6
