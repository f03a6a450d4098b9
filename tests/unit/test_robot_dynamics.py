"""The two directions of Eq. (1) on one state and on a batch."""

from __future__ import annotations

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
def test_forward_dynamics_matches_the_dense_dynamics(rng, damped):
    model = pin.buildSampleModelManipulator()
    D = np.linspace(0.5, 0.1, 6) if damped else np.zeros(6)
    robot = ftc.Robot(model, damping=D)
    Q, V = rng.uniform(-1, 1, (5, 6)), rng.uniform(-1, 1, (5, 6))
    TAU = rng.uniform(-5, 5, (5, 6))
    batch = robot.forward_dynamics(Q, V, TAU)  # abaInParallel
    for i in range(5):
        # ABA and a dense solve agree to round-off of O(cond(M)) ulps.
        np.testing.assert_allclose(
            robot.forward_dynamics(Q[i], V[i], TAU[i]),
            _reference_accel(robot, Q[i], V[i], TAU[i]),
            rtol=1e-9,
            atol=1e-9,
        )
        # One state (pin.aba) and a batch row (abaInParallel) run the same
        # C++ in the world convention.
        np.testing.assert_allclose(
            batch[i],
            robot.forward_dynamics(Q[i], V[i], TAU[i]),
            rtol=0,
            atol=1e-12,
        )


def test_inverse_dynamics_of_a_batch_is_each_row(rng):
    robot = ftc.Robot(
        pin.buildSampleModelManipulator(), damping=np.linspace(0.5, 0.1, 6)
    )
    Q, V, A = (rng.uniform(-1, 1, (4, 6)) for _ in range(3))
    batch = robot.inverse_dynamics(Q, V, A)  # rneaInParallel
    for i in range(4):
        single = robot.inverse_dynamics(Q[i], V[i], A[i])
        # Column test of Eq. (1): M a + C v + D v + g.
        dense = (
            robot.mass_matrix(Q[i]) @ A[i]
            + robot.coriolis_matrix(Q[i], V[i]) @ V[i]
            + robot.damping * V[i]
            + robot.gravity(Q[i])
        )
        np.testing.assert_allclose(single, dense, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(batch[i], single, rtol=0, atol=1e-12)
    with pytest.raises(ftc.ShapeError, match=r"a has shape \(3, 6\)"):
        robot.inverse_dynamics(Q, V, A[:3])


def test_assigning_damping_changes_the_dynamics(rng):
    robot = ftc.Robot(pin.buildSampleModelManipulator())
    q, v, tau = (rng.uniform(-1, 1, 6) for _ in range(3))
    free = robot.forward_dynamics(q, v, tau)
    robot.damping = np.full(6, 2.0)
    damped = robot.forward_dynamics(q, v, tau)
    np.testing.assert_allclose(
        damped, _reference_accel(robot, q, v, tau), rtol=1e-9, atol=1e-9
    )
    assert not np.allclose(free, damped)
    with pytest.raises(ValueError, match="read-only"):
        robot.damping[0] = 5.0  # in place would bypass the damping flag
    with pytest.raises(ftc.ShapeError, match=r"damping has shape \(2,\)"):
        robot.damping = [1.0, 2.0]


@pytest.mark.parametrize("damping", [None, [0.3, 0.1]])
def test_mimic_forward_dynamics_matches_the_dense_dynamics(
    paper_arm, rng, damping
):
    robot = ftc.Robot(paper_arm.model, damping=damping)
    assert robot.has_mimic
    Q, V = rng.uniform(-2, 2, (5, 2)), rng.uniform(-2, 2, (5, 2))
    TAU = rng.uniform(-50, 50, (5, 2))
    batch = robot.forward_dynamics(Q, V, TAU)
    for i in range(5):
        np.testing.assert_allclose(
            batch[i],
            _reference_accel(robot, Q[i], V[i], TAU[i]),
            rtol=1e-12,
            atol=1e-12,
        )


def test_an_indefinite_mass_matrix_is_a_nan_row_for_its_member_only(
    paper_arm, monkeypatch
):
    """The loop stops just that member (and PinocchioPlant.diagnose names
    the cause); the public method raises."""
    robot = ftc.Robot(paper_arm.model)
    original = pin.crba
    calls = []

    def crba(model, data, q):
        calls.append(1)
        M = original(model, data, q)
        return -M if len(calls) == 2 else M  # the second member's

    monkeypatch.setattr(pin, "crba", crba)
    Q, V, TAU = np.zeros((3, 2)), np.zeros((3, 2)), np.ones((3, 2))
    A = robot.forward_dynamics(Q, V, TAU, on_singular="nan")
    assert np.isnan(A[1]).all() and np.isfinite(A[[0, 2]]).all()
    calls.clear()
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        robot.forward_dynamics(Q, V, TAU)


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
    """Process pools pickle robots and controllers. (The paper's arm
    pickles through its load recipe: pin 4.1 unpickles a model with mimic
    joints into one whose RNEA crashes the interpreter;
    tests/regression/test_pickle_mimic.py.)"""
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


def test_the_kept_dissipation_rate_follows_the_damping():
    """The neutral rate is cached; a new damping gives the new rate."""
    import finite_time_ctrl as ftc

    robot = ftc.load_robot("ur5")
    robot.damping = np.full(robot.nv, 1.0)
    first = robot.dissipation_rate()
    assert robot.dissipation_rate() == first
    robot.damping = np.full(robot.nv, 2.0)  # the rate of M^-1 D doubles
    assert robot.dissipation_rate() == pytest.approx(2.0 * first, rel=1e-12)
    robot.coulomb_friction = np.zeros(robot.nv)
    assert robot.dissipation_rate() == pytest.approx(2.0 * first, rel=1e-12)
