"""The task-space law's declarations, checked as the joint-space law's.

TaskSpaceFIDC declares the theory of its task error dynamics (docs/
cartesian.md): with an exact model each position axis obeys Eq. (9)
exactly and the orientation obeys it up to a term of higher degree. The
tests check (1) the dilation identity of the commanded task acceleration,
(2) that the plant under the law's torque realises that acceleration, by
an independent finite difference of the task error along the motion,
(3) that the posture term acts in the null space only, and (4) the
settling-time scaling T(Delta_eps x0) = eps^(-k) T(x0) of Lemma 1 on the
closed loop.
"""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cartesian import kinematics as kin
from finite_time_ctrl.controllers import TaskSpaceFIDC
from tests.theory.closed_loop import Constant

EPSILONS = (0.3, 0.7, 1.6, 3.0)
POSTURES = {
    "ur5": np.array([0.0, -1.2, 1.5, -1.9, -1.57, 0.0]),
    "panda": np.array([0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.785, 0.0]),
}
FRAMES = {"ur5": "tool0", "panda": "panda_hand_tcp"}


@pytest.fixture(scope="module")
def ur5():
    return ftc.load_robot("ur5")


@pytest.fixture(scope="module")
def panda():
    return ftc.load_robot("panda")


@pytest.mark.parametrize("a1", [0.2, 0.5, 0.8])
def test_task_acceleration_is_homogeneous(a1, ur5, rng):
    """f(eps^r1 e, eps^r2 de) = eps^(k + r2) f(e, de), k + r1 = r2;
    rtol 1e-9 as for the joint-space law (round-off is ~1e-15)."""
    law = TaskSpaceFIDC(
        ur5, frame="tool0", Kp=[7, 3, 5, 2, 4, 6], Kd=[4, 2, 3, 1, 2, 3], a1=a1
    )
    k = law.homogeneity_degree
    r1, r2 = law.homogeneity_weights
    assert k == pytest.approx(a1 - 1) and r2 == pytest.approx(k + r1)
    assert law.finite_time
    for _ in range(20):
        e, de = rng.uniform(-0.5, 0.5, (2, 6))
        f = law.task_acceleration(e, de, 0.0)
        for eps in EPSILONS:
            lhs = law.task_acceleration(eps**r1 * e, eps**r2 * de, 0.0)
            np.testing.assert_allclose(lhs, eps ** (k + r2) * f, rtol=1e-9)


def test_an_other_a2_is_not_declared_finite_time(ur5):
    law = TaskSpaceFIDC(ur5, frame="tool0", Kp=5, Kd=3, a1=0.5, a2=0.5)
    assert law.homogeneity_degree is None and not law.finite_time


def _error_rate(law, q, v, q_d, v_d, a_d, qdd, h):
    """Central differences of the task error rate along the motion."""
    robot = law.robot
    out = []
    for s in (h, -h):
        qs = robot.integrate(q, s * v + 0.5 * s * s * qdd)
        vs = v + s * qdd
        qds = robot.integrate(q_d, s * v_d + 0.5 * s * s * a_d)
        out.append(law.task_errors(qs, vs, qds, v_d + s * a_d, a_d)[1])
    return (out[0] - out[1]) / (2 * h)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_the_plant_realises_the_commanded_task_acceleration(
    name, rng, request
):
    """With the exact model, d/dt de = -Kp Sig(e)^a1 - Kd Sig(de)^a2 on
    every task axis. de is differentiated numerically (h = 1e-5 s: the
    O(h^2) truncation and the O(1e-16 / h) round-off both stay below
    1e-8 of the O(1..10) accelerations; rtol 1e-6 keeps two orders)."""
    robot = request.getfixturevalue(name)
    law = TaskSpaceFIDC(robot, frame=FRAMES[name], Kp=40, Kd=20, a1=0.6)
    for _ in range(5):
        q_d = robot.integrate(POSTURES[name], rng.uniform(-0.2, 0.2, robot.nv))
        q = robot.integrate(q_d, rng.uniform(-0.05, 0.05, robot.nv))
        v_d, v, a_d = rng.uniform(-0.5, 0.5, (3, robot.nv))
        tau = law.torque(q, v, q_d, v_d, a_d)
        qdd = robot.forward_dynamics(q, v, tau)
        e, de, _ = law.task_errors(q, v, q_d, v_d, a_d)
        want = law.task_acceleration(e, de, 0.0)
        got = _error_rate(law, q, v, q_d, v_d, a_d, qdd, 1e-5)
        np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-7)


def test_the_posture_acts_in_the_null_space_only(panda, rng):
    """Changing the posture gains changes the joint acceleration of the
    redundant Panda but not its task acceleration J qdd + dJ qd."""
    soft = TaskSpaceFIDC(
        panda,
        frame="panda_hand_tcp",
        Kp=40,
        Kd=20,
        a1=0.5,
        Kp_null=1.0,
        Kd_null=1.0,
    )
    stiff = TaskSpaceFIDC(
        panda,
        frame="panda_hand_tcp",
        Kp=40,
        Kd=20,
        a1=0.5,
        Kp_null=400.0,
        Kd_null=40.0,
    )
    model, data = panda.model, panda.model.createData()
    fid = kin.frame_id(panda, "panda_hand_tcp")
    q_d = POSTURES["panda"]
    q = panda.integrate(q_d, rng.uniform(-0.1, 0.1, panda.nv))
    v, v_d, a_d = rng.uniform(-0.3, 0.3, (3, panda.nv))
    acc = []
    for law in (soft, stiff):
        qdd = panda.forward_dynamics(q, v, law.torque(q, v, q_d, v_d, a_d))
        *_, ddp, dw = kin.state(model, data, fid, q, v, qdd)
        acc.append((qdd, np.concatenate([ddp, dw])))
    assert np.abs(acc[0][0] - acc[1][0]).max() > 1.0
    np.testing.assert_allclose(acc[0][1], acc[1][1], rtol=1e-9, atol=1e-9)


SET_POINT = np.array([0.3, 1.2])  # [rad]: the paper arm's elbow bent


def _start(law, e0):
    """The configuration whose tip is e0 from the set point's (Newton)."""
    robot, rows = law.robot, np.array([0, 2])
    model, data = robot.model, robot.model.createData()
    fid = kin.frame_id(robot, law.frame)
    target = kin.pose(model, data, fid, SET_POINT)[0][rows] + e0
    q = SET_POINT.copy()
    for _ in range(30):
        p = kin.pose(model, data, fid, q)[0][rows]
        J = kin.jacobian(model, data, fid, q)[rows]
        q = q + np.linalg.solve(J, target - p)
    return q


def _task_settling(law, e0, tol, dt, t_final):
    ro = ftc.simulate(
        law.robot,
        law,
        Constant(SET_POINT),
        _start(law, e0),
        t_final=t_final,
        dt=dt,
    )
    p, _ = kin.poses(law.robot, law.frame, ro.q)
    p_d, _ = kin.poses(law.robot, law.frame, SET_POINT[None])
    inside = np.abs(p[:, [0, 2]] - p_d[0, [0, 2]]) < tol
    last_out = [
        np.flatnonzero(~c)[-1] + 1 if (~c).any() else 0 for c in inside.T
    ]
    assert inside[-1].all()
    return ro.t[last_out]


def test_task_settling_time_scales_under_dilation(paper_arm):
    """T(eps^r1 e0) = eps^(-k) T(e0) with tol and dt dilated too, as for
    the joint-space law; times agree within 3 sampling periods."""
    law = TaskSpaceFIDC(
        paper_arm, frame="tool", Kp=50, Kd=25, a1=0.5, axes=("x", "z")
    )
    k = law.homogeneity_degree
    r1 = law.homogeneity_weights[0]
    e0, tol, dt = np.array([0.06, -0.04]), 1e-4, 1e-3
    T = _task_settling(law, e0, tol, dt, 1.0)
    for eps in (0.5, 2.0):
        dt_eps = eps ** (-k) * dt
        T_eps = _task_settling(
            law,
            eps**r1 * e0,
            eps**r1 * tol,
            dt_eps,
            round(1.0 * eps ** (-k) / dt_eps) * dt_eps,
        )
        np.testing.assert_allclose(T_eps, eps ** (-k) * T, atol=3 * dt_eps)
