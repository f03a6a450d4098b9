"""The plant's bound forward-dynamics kernel and its 2x2 solve."""

from __future__ import annotations

import functools
import pickle

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.robot import _solve_spd


def _reference_accel(robot, q, v, tau):
    """M^-1 (tau - C v - D v - g), from the dense terms."""
    rhs = (
        tau
        - robot.coriolis_matrix(q, v) @ v
        - robot.damping * v
        - robot.gravity(q)
    )
    return np.linalg.solve(robot.mass_matrix(q), rhs)


@pytest.mark.parametrize("damped", [False, True])
def test_kernel_is_bare_aba_and_matches_the_dense_dynamics(rng, damped):
    model = pin.buildSampleModelManipulator()
    D = np.linspace(0.5, 0.1, 6) if damped else np.zeros(6)
    robot = ftc.Robot(model, damping=D)
    # Undamped: the kernel is pin.aba itself, bound by functools.partial.
    assert isinstance(robot._fd, functools.partial) is (not damped)
    for _ in range(5):
        q, v = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
        tau = rng.uniform(-5, 5, 6)
        # ABA and a dense solve agree to round-off of O(cond(M)) ulps.
        np.testing.assert_allclose(
            robot._fd(q, v, tau),
            _reference_accel(robot, q, v, tau),
            rtol=1e-9,
            atol=1e-9,
        )
        np.testing.assert_array_equal(
            robot._fd(q, v, tau), robot.forward_dynamics(q, v, tau)
        )


def test_assigning_damping_rebinds_the_kernel(rng):
    robot = ftc.Robot(pin.buildSampleModelManipulator())
    q, v, tau = (rng.uniform(-1, 1, 6) for _ in range(3))
    free = robot._fd(q, v, tau)
    robot.damping = np.full(6, 2.0)
    damped = robot._fd(q, v, tau)
    np.testing.assert_allclose(
        damped, _reference_accel(robot, q, v, tau), rtol=1e-9, atol=1e-9
    )
    assert not np.allclose(free, damped)
    with pytest.raises(ftc.ShapeError, match=r"damping has shape \(2,\)"):
        robot.damping = [1.0, 2.0]


@pytest.mark.parametrize("damping", [None, [0.3, 0.1]])
def test_mimic_kernel_matches_the_dense_dynamics(paper_arm, rng, damping):
    robot = ftc.Robot(paper_arm.model, damping=damping)
    assert robot.has_mimic
    for _ in range(5):
        q, v = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2)
        tau = rng.uniform(-50, 50, 2)
        np.testing.assert_allclose(
            robot._fd(q, v, tau),
            _reference_accel(robot, q, v, tau),
            rtol=1e-12,
            atol=1e-12,
        )


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_solve_spd_solves_and_refuses_indefinite_matrices(rng, n):
    A = rng.standard_normal((n, n))
    M = A @ A.T + n * np.eye(n)
    b = rng.standard_normal(n)
    x = _solve_spd(M, b)
    # Backward error of a stable solve: |M x - b| ~ eps |M| |x|.
    np.testing.assert_allclose(M @ x, b, rtol=0, atol=1e-13 * n * (1 + n))
    bad = M.copy()
    bad[0, 0] = -1.0
    with pytest.raises(np.linalg.LinAlgError):
        _solve_spd(bad, b)


def test_a_robot_pickles_and_simulates_the_same():
    """Process pools pickle robots and controllers; the bound kernel is
    rebuilt on the other side. (Not the paper's arm: pin 4.1 unpickles a
    model with mimic joints into one whose RNEA crashes the interpreter,
    on every branch; see docs/performance.md.)"""
    arm6 = ftc.Robot(
        pin.buildSampleModelManipulator(), damping=np.linspace(0.5, 0.1, 6)
    )
    undamped = ftc.Robot(pin.buildSampleModelManipulator())
    for robot in (undamped, arm6):
        ctrl = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
        ctrl2 = pickle.loads(pickle.dumps(ctrl))
        traj = ftc.trajectories.PaperTrajectory(
            amplitude=np.full(robot.nv, 0.5), frequency=np.full(robot.nv, 2.0)
        )
        q0 = np.full(robot.nq, 0.3)
        a = ftc.simulate(robot, ctrl, traj, q0, t_final=0.2, dt=1e-3)
        b = ftc.simulate(ctrl2.robot, ctrl2, traj, q0, t_final=0.2, dt=1e-3)
        np.testing.assert_array_equal(a.q, b.q)
        np.testing.assert_array_equal(a.tau, b.tau)
