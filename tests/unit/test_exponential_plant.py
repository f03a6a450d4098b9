"""The implicit (exponential RK4) plant: stiff damping without substeps.

Observed: URDF damping relaxing velocities at 1.5e4 1/s made the
explicit plant take 373 substeps per 1 ms period on xarm7.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.paper import Q0, paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory

INERTIA = 0.02  # [kg m^2], the joint's inertia about its axis


def _one_joint(damping):
    """A single joint turning about the vertical: M = INERTIA, g = 0."""
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "spin")
    # A point mass on the axis plus a rotational inertia: M is constant.
    inertia = pin.Inertia(
        1.0, np.zeros(3), np.diag([INERTIA, INERTIA, INERTIA])
    )
    model.appendBodyToJoint(j, inertia, pin.SE3.Identity())
    return ftc.Robot(model, damping=np.array([damping]))


def _closed_form(t, q0, v0, tau, d):
    """Exact q(t), v(t) of INERTIA dv/dt = tau - d v, torque held."""
    lam = d / INERTIA
    v_inf = tau / d
    decay = math.exp(-lam * t)
    v = v_inf + (v0 - v_inf) * decay
    q = q0 + v_inf * t + (v0 - v_inf) * (-math.expm1(-lam * t)) / lam
    return q, v


@pytest.mark.parametrize("lam_h", [0.1, 10.0, 1e4])
def test_a_held_torque_on_a_damped_joint_follows_the_closed_form(lam_h):
    """M dv/dt = tau - D v at constant tau: exact in any step.

    With M, g and C constant the part the method does not integrate
    exactly (N) is constant, and exponential RK4 then reproduces the
    exact flow; what is left is round-off, a few ulps per step. Over 50
    steps that is below 1e-13 of the state's size; 1e-12 leaves margin.
    The relaxation rate ranges from gentle to 1e4 times the step's
    inverse, where explicit RK4 (stable to h * rate = 2.78) blows up.
    """
    h = 1e-3  # [s]
    d = lam_h * INERTIA / h  # [N m s/rad]
    robot = _one_joint(d)
    plant = ftc.PinocchioPlant(robot, substeps=1, dissipation="implicit")
    assert plant.steps_exponentially(h)
    q, v = np.array([[0.3]]), np.array([[-2.0]])
    tau = np.array([[1.5]])  # [N m]
    for k in range(1, 51):
        q, v = plant.step(q, v, tau, h)
        q_ref, v_ref = _closed_form(k * h, 0.3, -2.0, 1.5, d)
        scale = 1.0 + abs(q_ref) + abs(v_ref)
        assert abs(q[0, 0] - q_ref) <= 1e-12 * scale
        assert abs(v[0, 0] - v_ref) <= 1e-12 * scale
    if lam_h > 2.78:
        explicit = ftc.PinocchioPlant(
            robot, substeps=1, dissipation="explicit"
        )
        q, v = np.array([[0.3]]), np.array([[-2.0]])
        with np.errstate(over="ignore", invalid="ignore"):
            for _ in range(50):
                q, v = explicit.step(q, v, tau, h)
        assert not abs(v[0, 0]) < 1e6  # unstable (or overflowed)


def test_the_exponential_plant_has_order_four_under_stiff_damping(paper_arm):
    """Global error at a fixed time falls as h^4, as Cox–Matthews state.

    The paper's arm with damping relaxing at up to 228 1/s, held torques
    over 20 ms periods: h * rate runs from 4.6 (one substep) to 0.57, the
    stiff range where explicit RK4 needs substeps for stability. The
    reference has 64 substeps; by the order its error is (8/64)^4 = 2.4e-4
    of the 8-substep one, far below the differences fitted. It agrees
    with explicit RK4 at 2000 substeps (h * rate = 2.3e-3, error below
    1e-13) to that 8-substep error times 2.4e-4, about 1e-12: the two
    modes integrate the same ODE.
    """
    paper_arm.damping = [200.0, 100.0]  # [N m s/rad]
    assert paper_arm.dissipation_rate() > 200.0
    ctrl = paper_controllers(paper_arm)["IDC"]

    def final(substeps, mode="implicit"):
        ro = ftc.simulate(
            ftc.PinocchioPlant(paper_arm, substeps, dissipation=mode),
            ctrl,
            PaperTrajectory(),
            Q0,
            t_final=0.5,
            dt=0.02,
        )
        return np.concatenate([ro.q[-1], ro.v[-1]])

    exact = final(64)
    errors = [np.abs(final(s) - exact).max() for s in (1, 2, 4, 8)]
    slopes = np.diff(np.log(errors)) / np.log(0.5)
    # Within a few tenths of the asymptotic order, as in
    # test_each_integrator_has_the_order_it_declares.
    np.testing.assert_allclose(slopes, 4.0, atol=0.4)
    explicit = final(2000, "explicit")
    assert np.abs(exact - explicit).max() <= 10 * 2.4e-4 * errors[-1]


@pytest.mark.parametrize("damping", [0.0, 0.05])
def test_the_default_plant_takes_rk4_steps_where_they_are_accurate(
    paper_arm, damping
):
    """No dissipation, or h * rate <= 0.25: the default's numbers are RK4's.

    The paper's arm without damping, and with damping relaxing at 0.057
    1/s (h * rate = 6e-5 at 1 ms); both "auto" (the default) and, without
    damping, "implicit" take the explicit steps, bit for bit.
    """
    paper_arm.damping = [damping, damping]
    assert paper_arm.dissipation_rate() * 1e-3 <= 0.25
    ctrl = paper_controllers(paper_arm)["FIDC"]
    modes = ["auto", "explicit"] + (["implicit"] if damping == 0.0 else [])
    runs = [
        ftc.simulate(
            ftc.PinocchioPlant(paper_arm, dissipation=mode),
            ctrl,
            PaperTrajectory(),
            Q0,
            t_final=0.2,
            dt=1e-3,
        )
        for mode in modes
    ]
    assert ftc.PinocchioPlant(paper_arm).dissipation == "auto"
    assert not ftc.PinocchioPlant(paper_arm).steps_exponentially(1e-3)
    for other in runs[1:]:
        np.testing.assert_array_equal(runs[0].q, other.q)
        np.testing.assert_array_equal(runs[0].v, other.v)


def test_auto_steps_exponentially_above_a_quarter():
    """h * rate > 0.25: the stiff arms; z1 at 1 ms has h * rate = 346."""
    z1 = ftc.load_robot("z1")
    plant = ftc.PinocchioPlant(z1)
    assert plant.steps_exponentially(1e-3) and plant.substeps(1e-3) == 1
    explicit = ftc.PinocchioPlant(z1, dissipation="explicit")
    assert not explicit.steps_exponentially(1e-3)
    assert explicit.substeps(1e-3) == 173
    # The rollout records how it was integrated.
    law = ftc.FIDC(z1, Kp=50.0, Kd=25.0, a1=0.5)
    traj = ftc.trajectories.Sinusoid(z1, 0.1, 2.0, center=z1.neutral())
    ro = ftc.simulate(z1, law, traj, z1.neutral(), t_final=0.01, dt=1e-3)
    assert ro.settings["plant"]["dissipation"] == {
        "mode": "auto",
        "exponential": True,
    }


def test_a_batch_member_steps_as_it_does_alone(paper_arm, rng):
    """The exponential step is row by row: a batch is its members."""
    paper_arm.damping = [5.0, 2.0]
    paper_arm.coulomb_friction = [0.5, 0.3]
    plant = ftc.PinocchioPlant(paper_arm, dissipation="implicit")
    q = rng.standard_normal((4, 2))
    v = 0.02 * rng.standard_normal((4, 2))
    tau = rng.standard_normal((4, 2))
    qb, vb = plant.step(q, v, tau, 1e-3)
    for i in range(4):
        qi, vi = plant.step(q[i : i + 1], v[i : i + 1], tau[i : i + 1], 1e-3)
        np.testing.assert_array_equal(qb[i], qi[0])
        np.testing.assert_array_equal(vb[i], vi[0])


def test_a_mass_matrix_that_stops_being_positive_definite_is_named(
    paper_arm, monkeypatch
):
    """The exponential step factors M(q): its failure has its message.

    On NumPy, whose pin.crba is replaced here; the engine's twin meets a
    mass matrix that is not positive definite in
    tests/unit/engine/test_stage_agreement.py.
    """
    paper_arm.damping = [500.0, 500.0]  # [N m s/rad]
    assert ftc.PinocchioPlant(paper_arm).steps_exponentially(1e-3)
    ctrl = paper_controllers(paper_arm)["IDC"]
    original = pin.crba
    calls = []

    def crba(model, data, q):
        calls.append(1)
        M = original(model, data, q)
        return -M if len(calls) > 5 else M

    monkeypatch.setattr(pin, "crba", crba)
    ro = ftc.simulate(
        paper_arm,
        ctrl,
        PaperTrajectory(),
        Q0,
        t_final=0.05,
        dt=1e-3,
        throw=False,
        engine="numpy",
    )
    assert ro.status == -1
    assert "mass matrix stopped being positive definite" in ro.message
