"""simulate() against a plain, obviously-correct loop written here.

The library's loop is tuned for speed (fused RK4 stages, precomputed
constants, a closed-form solve for small mimic models). The reference below
is the textbook version: the controllers' torques from the dense terms
``M(q)``, ``C(q, v)``, ``g(q)`` of Eq. (1) (never RNEA), the plant's
acceleration by ``solve(M, tau - C v - D v - g)`` (never ABA), and the
classical four-stage Runge–Kutta tableau on the stacked state. The two are
independent implementations of the same maths.

Tolerance: both loops evaluate the same functions with different
floating-point operation orders, so each step differs by a few ulps of the
state (~1e-15 for states of order 1). The closed loops are contracting, so
those differences do not grow much; but ``Sig(x)^a`` with ``a < 1`` has
derivative ``a |x|^(a-1)``, which amplifies a perturbation of a tiny error
``x`` (at ``|x| = 1e-6`` and ``a = 0.5`` by 500). A horizon of 0.6 s keeps
every error above 1e-4, where that gain is below 50, so 1e-12 (absolute, on
states of order 1, and relative on torques of order 100) leaves a margin
of a few hundred over the ulp-level differences observed (~1e-14).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.trajectories import PaperTrajectory, Trajectory

T_FINAL = 0.6  # [s]
DT = 1e-3  # [s]


def _sig(x, a):
    # Written differently from the library on purpose: sign times power.
    return np.sign(x) * np.abs(x) ** a


def _reference_torque(ctrl, robot, q, v, qd, vd, ad):
    """Eqs. (7), (17), (18), (19) from the dense M, C, g of the model."""
    M = robot.mass_matrix(q)
    C = robot.coriolis_matrix(q, v)
    g = robot.gravity(q)
    D = robot.damping
    e = pin.difference(robot.model, qd, q)
    de = v - vd
    if isinstance(ctrl, ftc.FIDC):
        u = ad - ctrl.Kp * _sig(e, ctrl.a1) - ctrl.Kd * _sig(de, ctrl.a2)
        return M @ u + C @ v + D * v + g
    if isinstance(ctrl, ftc.IDC):
        u = ad - ctrl.Kp * e - ctrl.Kd * de
        return M @ u + C @ v + D * v + g
    if isinstance(ctrl, ftc.CTSM):
        s = e + ctrl.beta * _sig(de, ctrl.gamma)
        u = (
            _sig(de, 2.0 - ctrl.gamma) / (ctrl.beta * ctrl.gamma)
            + ctrl.k1 * s
            + ctrl.k2 * _sig(s, ctrl.r)
        )
        return M @ ad + C @ v + D * v + g - M @ u
    if isinstance(ctrl, ftc.CFPDPlus):
        return (
            -ctrl.Kp * _sig(e, ctrl.a1)
            - ctrl.Kd * _sig(de, ctrl.a2)
            + M @ ad
            + C @ vd
            + D * vd
            + g
        )
    raise AssertionError(type(ctrl))


def _reference_rollout(plant, ctrl, traj, q0, t_final, dt, substeps):
    """ZOH at t_k = k dt, classical RK4 by the book, on the Lie group."""
    model = plant.model
    n = round(t_final / dt)
    h = dt / substeps

    def f(q, v, tau):
        M = plant.mass_matrix(q)
        rhs = (
            tau
            - plant.coriolis_matrix(q, v) @ v
            - plant.damping * v
            - plant.gravity(q)
        )
        return np.linalg.solve(M, rhs)

    q = np.array(q0, dtype=float)
    v = np.zeros(plant.nv)
    Q, V, TAU = [], [], []
    for k in range(n + 1):
        qd, vd, ad = traj(k * dt)
        tau = _reference_torque(ctrl, ctrl.robot, q, v, qd, vd, ad)
        Q.append(q)
        V.append(v)
        TAU.append(tau)
        for _ in range(substeps):
            # Stage i: configuration q (+) c_i h k_{i-1}^q, velocity
            # v + c_i h k_{i-1}^v, with k^q = velocity, k^v = acceleration.
            k1q, k1v = v, f(q, v, tau)
            q2 = pin.integrate(model, q, 0.5 * h * k1q)
            k2q, k2v = v + 0.5 * h * k1v, None
            k2v = f(q2, k2q, tau)
            q3 = pin.integrate(model, q, 0.5 * h * k2q)
            k3q = v + 0.5 * h * k2v
            k3v = f(q3, k3q, tau)
            q4 = pin.integrate(model, q, h * k3q)
            k4q = v + h * k3v
            k4v = f(q4, k4q, tau)
            q = pin.integrate(
                model, q, h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q)
            )
            v = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
    return np.array(Q), np.array(V), np.array(TAU)


def _controllers(robot):
    n = robot.nv
    return [
        ftc.FIDC(
            robot, Kp=np.linspace(50, 40, n), Kd=np.linspace(25, 20, n), a1=0.5
        ),
        ftc.IDC(robot, Kp=np.linspace(50, 40, n), Kd=np.linspace(25, 20, n)),
        ftc.CTSM(robot, beta=0.5, gamma=1.5, k1=25.0, k2=20.0, r=0.2),
        ftc.CFPDPlus(
            robot, Kp=np.linspace(50, 40, n), Kd=np.linspace(25, 20, n), a1=0.5
        ),
    ]


class _AngleTrajectory(Trajectory):
    """Eq. (16)-like angles, stored as (cos, sin) for continuous joints."""

    def __init__(self, n):
        self._angles = PaperTrajectory(
            amplitude=np.linspace(1.5, 1.0, n),
            frequency=np.linspace(2.0, 3.0, n),
        )
        self.nq, self.nv = 2 * n, n

    def evaluate(self, t):
        th, w, a = self._angles.evaluate(t)
        q = np.stack([np.cos(th), np.sin(th)], axis=-1).reshape(len(t), -1)
        return q, w, a


def _continuous_arm():
    """A 3-link planar arm on unbounded revolute joints (nq=6, nv=3)."""
    model = pin.Model()
    parent = 0
    for i in range(3):
        placement = pin.SE3(np.eye(3), np.array([0.0, 0.0, -0.4 * (i > 0)]))
        parent = model.addJoint(
            parent, pin.JointModelRUBY(), placement, f"j{i}"
        )
        inertia = pin.Inertia(
            4.0 - i,
            np.array([0.0, 0.0, -0.2]),
            np.diag([0.3, 0.25 - 0.05 * i, 0.1]),
        )
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    return model


CASES = {
    # The paper's arm: a mimic joint, so forward dynamics is not ABA.
    "paper_2dof": lambda: (
        ftc.load_robot("paper_2dof"),
        PaperTrajectory(),
        [2.0, -1.0],
    ),
    # A 6-DOF revolute arm with viscous damping: ABA plus D v.
    "sample_6dof_damped": lambda: (
        ftc.Robot(
            pin.buildSampleModelManipulator(), damping=np.linspace(0.5, 0.1, 6)
        ),
        PaperTrajectory(
            amplitude=np.linspace(1.0, 0.5, 6),
            frequency=np.linspace(1.0, 2.5, 6),
        ),
        np.linspace(0.4, -0.3, 6),
    ),
    # Continuous joints: nq != nv, configurations on the Lie group.
    "continuous_3dof": lambda: (
        ftc.Robot(_continuous_arm()),
        _AngleTrajectory(3),
        # Every error starts away from 0 (see the module docstring).
        np.array(
            [
                np.cos(0.5),
                np.sin(0.5),
                np.cos(0.3),
                np.sin(0.3),
                np.cos(-0.4),
                np.sin(-0.4),
            ]
        ),
    ),
}


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize(
    "index", range(4), ids=["FIDC", "IDC", "CTSM", "CFPD+"]
)
@pytest.mark.parametrize("substeps", [1, 2])
def test_simulate_matches_the_textbook_loop(case, index, substeps):
    robot, traj, q0 = CASES[case]()
    # The controller gets its own Robot, as a user would build it.
    ctrl = _controllers(ftc.Robot(robot.model, damping=robot.damping))[index]
    ro = ftc.simulate(
        robot, ctrl, traj, q0, t_final=T_FINAL, dt=DT, substeps=substeps
    )
    Q, V, TAU = _reference_rollout(
        robot, ctrl, traj, q0, T_FINAL, DT, substeps
    )
    assert ro.q.shape == Q.shape
    np.testing.assert_allclose(ro.q, Q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ro.v, V, rtol=0, atol=1e-12)
    scale = np.max(np.abs(TAU))
    np.testing.assert_allclose(ro.tau, TAU, rtol=0, atol=1e-12 * scale)


def test_a_trajectory_sampled_with_wrong_shapes_is_named():
    """Not broadcast in silence: the sample must be (times, nv)."""
    import finite_time_ctrl as ftc
    from finite_time_ctrl.trajectories import Trajectory

    class Flat(Trajectory):
        nq = nv = 2

        def evaluate(self, t):
            return (
                np.zeros((t.size, 2)),
                np.zeros((t.size, 2)),
                np.zeros((t.size, 1)),
            )

    arm = ftc.load_robot("paper_2dof")
    ctrl = ftc.IDC(arm, Kp=50.0, Kd=25.0)
    with pytest.raises(ftc.ShapeError, match=r"returned a of shape \(4, 1\)"):
        ftc.simulate(arm, ctrl, Flat(), [0.0, 0.0], t_final=0.003, dt=1e-3)
