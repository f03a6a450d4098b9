"""The Plant protocol: a user's plant runs in simulate and simulate_batch."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.paper import Q0, paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory


class EulerArm:
    """A user's plant in a few lines: semi-implicit Euler on a Robot."""

    def __init__(self, robot):
        self.model = robot  # not called robot: the loop must not need it
        self.nq, self.nv = robot.nq, robot.nv

    def step(self, q, v, tau, dt):
        v = v + dt * self.model.forward_dynamics(q, v, tau)
        return q + dt * v, v


class Exploding:
    """A plant whose state becomes non-finite after a few steps."""

    nq = nv = 2

    def __init__(self):
        self.calls = 0

    def step(self, q, v, tau, dt):
        self.calls += 1
        return q, v * (np.inf if self.calls == 3 else 1.0)


def test_a_user_plant_is_a_plant_and_needs_no_base_class(paper_arm):
    assert isinstance(EulerArm(paper_arm), ftc.Plant)
    assert isinstance(ftc.PinocchioPlant(paper_arm), ftc.Plant)
    assert not isinstance(paper_arm, ftc.Plant)  # a Robot is wrapped


def test_a_user_plant_runs_in_simulate_and_simulate_batch(paper_arm):
    """Its rollouts are the library's Euler plant's, step for step."""
    ctrl = paper_controllers(paper_arm)["FIDC"]
    traj = PaperTrajectory()
    mine = ftc.simulate(
        EulerArm(paper_arm), ctrl, traj, Q0, t_final=0.5, dt=1e-3
    )
    ours = ftc.simulate(
        paper_arm,
        ctrl,
        traj,
        Q0,
        t_final=0.5,
        dt=1e-3,
        integrator="euler",
        substeps=1,
    )
    # The same operations in the same order: equal to rounding.
    np.testing.assert_allclose(mine.q, ours.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(mine.tau, ours.tau, rtol=1e-12, atol=1e-9)
    q0 = np.array(Q0) + np.array([[0.0, 0.0], [0.2, 0.1], [-0.1, 0.3]])
    batch = ftc.simulate_batch(
        EulerArm(paper_arm), ctrl, traj, q0, t_final=0.5, dt=1e-3
    )
    np.testing.assert_allclose(batch[0].q, mine.q, rtol=0, atol=1e-12)
    # A plant without describe(dt) is named by its class and repr.
    plant = mine.settings["plant"]
    assert plant["class"].endswith("EulerArm")
    assert plant["repr"].startswith("<")


def test_a_user_plant_that_diverges_is_reported(paper_arm):
    ctrl = paper_controllers(paper_arm)["IDC"]
    ro = ftc.simulate(
        Exploding(),
        ctrl,
        PaperTrajectory(),
        Q0,
        t_final=0.01,
        dt=1e-3,
        throw=False,
    )
    assert ro.status == -1 and len(ro) == 3
    assert "diverged at t=0.003 s" in ro.message
    # Joint names come from the controller's robot, the plant has none.
    assert "joint 'joint1'" in ro.message


def test_settings_of_the_pinocchio_plant_are_refused_for_a_plant(paper_arm):
    ctrl = paper_controllers(paper_arm)["IDC"]
    with pytest.raises(ftc.SettingError, match="set them on your plant"):
        ftc.simulate(
            EulerArm(paper_arm),
            ctrl,
            PaperTrajectory(),
            Q0,
            t_final=0.01,
            dt=1e-3,
            substeps=2,
        )
    with pytest.raises(TypeError, match="Robot or a Plant"):
        ftc.simulate(
            object(), ctrl, PaperTrajectory(), Q0, t_final=0.01, dt=1e-3
        )


def test_automatic_substeps_follow_the_damping_and_are_capped():
    """The explicit mode's substeps come from RK4's stability bound."""
    model = pin.buildSampleModelManipulator()
    stiff = ftc.Robot(model, damping=np.full(6, 50.0))
    rate = stiff.damping_rate()
    plant = ftc.PinocchioPlant(stiff, dissipation="explicit")
    dt = 5e-2  # [s]; rate * dt = 7.4
    n = plant.substeps(dt)
    # RK4's real stability bound is 2.78; the plant keeps h * rate <= 2
    # with the fewest substeps that do.
    assert n > 1
    assert (dt / n) * rate <= 2.0 + 1e-12
    assert (dt / (n - 1)) * rate > 2.0
    assert ftc.PinocchioPlant(ftc.Robot(model)).substeps(dt) == 1
    huge = ftc.PinocchioPlant(
        ftc.Robot(model, damping=np.full(6, 1e12)), dissipation="explicit"
    )
    with pytest.raises(ftc.SettingError, match="MAX_SUBSTEPS=10000"):
        huge.substeps(1e-2)
    with pytest.raises(ftc.SettingError, match=r"\[1, 10000\]"):
        ftc.PinocchioPlant(stiff, substeps=0)


def test_implicit_substeps_come_from_accuracy_not_the_damping():
    """Steps of at most EXPONENTIAL_STEP, whatever the relaxation rate."""
    from finite_time_ctrl.plants.pinocchio_plant import EXPONENTIAL_STEP

    model = pin.buildSampleModelManipulator()
    for d in (50.0, 1e12):
        robot = ftc.Robot(model, damping=np.full(6, d))
        plant = ftc.PinocchioPlant(robot, dissipation="implicit")
        assert plant.steps_exponentially(EXPONENTIAL_STEP)
        assert plant.substeps(EXPONENTIAL_STEP) == 1
        assert plant.substeps(3 * EXPONENTIAL_STEP) == 3
        assert plant.substeps(3.5 * EXPONENTIAL_STEP) == 4
    with pytest.raises(ftc.SettingError, match="MAX_SUBSTEPS=10000"):
        plant.substeps(10_001 * EXPONENTIAL_STEP)


def test_the_dissipation_mode_is_checked_and_shown():
    model = pin.buildSampleModelManipulator()
    robot = ftc.Robot(model, damping=np.full(6, 1.0))
    assert ftc.PinocchioPlant(robot, integrator="euler").dissipation == (
        "explicit"
    )
    assert "dissipation='auto'" in repr(ftc.PinocchioPlant(robot))
    with pytest.raises(
        ftc.SettingError, match="'auto', 'implicit', 'explicit'"
    ):
        ftc.PinocchioPlant(robot, dissipation="exact")
    with pytest.raises(ftc.SettingError, match="needs integrator='rk4'"):
        ftc.PinocchioPlant(
            robot, integrator="midpoint", dissipation="implicit"
        )


def test_a_mass_matrix_that_stops_being_positive_definite_is_named(
    paper_arm, monkeypatch
):
    """Not one 'diverged' for every failure: the cause has its message."""
    ctrl = paper_controllers(paper_arm)["FIDC"]
    original = pin.crba
    calls = []

    def crba(model, data, q):
        calls.append(1)
        M = original(model, data, q)
        return -M if len(calls) > 20 else M  # from the 6th step on

    monkeypatch.setattr(pin, "crba", crba)
    ro = ftc.simulate(
        paper_arm,
        ctrl,
        PaperTrajectory(),
        Q0,
        t_final=0.05,
        dt=1e-3,
        throw=False,
        engine="numpy",  # the patched crba is the NumPy path's (the
        # engine's is tested in tests/unit/engine/test_agreement.py)
    )
    assert ro.status == -1 and len(ro) == 6
    assert (
        "mass matrix stopped being positive definite between t=0.005 s"
        in ro.message
    )
    assert "diverged" not in ro.message
