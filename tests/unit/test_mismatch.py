"""perturbed(): the plant of a mismatch study, checked against Pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.mismatch import perturbed


@pytest.fixture(scope="module")
def ur5():
    return ftc.load_robot("ur5")


def q_of(robot):
    return robot.neutral() + np.linspace(0.3, -0.4, robot.nq)


def test_every_link_scaled_scales_m_and_g(ur5):
    """M(q) and g(q) are linear in the masses and inertias."""
    heavy = perturbed(ur5, mass_scale=1.3)
    q = q_of(ur5)
    np.testing.assert_allclose(
        heavy.mass_matrix(q), 1.3 * ur5.mass_matrix(q), rtol=1e-12, atol=1e-14
    )
    np.testing.assert_allclose(
        heavy.gravity(q), 1.3 * ur5.gravity(q), rtol=1e-12, atol=1e-14
    )
    # The nominal is untouched.
    assert ur5.model.inertias[3].mass == pytest.approx(
        ftc.load_robot("ur5").model.inertias[3].mass, rel=0
    )


def test_links_scaled_one_by_one(ur5):
    names = list(ur5.model.names)[1:]
    every = perturbed(ur5, mass_scale=dict.fromkeys(names, 0.7))
    q = q_of(ur5)
    np.testing.assert_allclose(
        every.mass_matrix(q), 0.7 * ur5.mass_matrix(q), rtol=1e-12, atol=1e-14
    )
    one = perturbed(ur5, mass_scale={names[-1]: 2.0})
    changed = np.flatnonzero(
        ~np.isclose(one.gravity(q), ur5.gravity(q), rtol=1e-12, atol=1e-12)
    )
    # Only the joints that carry the last link feel it (the last is
    # about the wrist's own axis, so its gravity torque may not change).
    assert changed.size >= 1
    assert one.model.inertias[6].mass == pytest.approx(
        2.0 * ur5.model.inertias[6].mass, rel=1e-15
    )


def test_a_payload_at_a_frame_adds_its_weight_through_the_jacobian(ur5):
    """g(q) gains J_p(q)^T m g_0 at the frame's origin, independently."""
    m = 1.5  # [kg]
    loaded = perturbed(ur5, payload=(m, "tool0"))
    q = q_of(ur5)
    model, data = ur5.model, ur5.model.createData()
    fid = model.getFrameId("tool0")
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    J = pin.getFrameJacobian(
        model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    )[:3]
    weight = -m * model.gravity.linear  # the force holding it up [N]
    np.testing.assert_allclose(
        loaded.gravity(q) - ur5.gravity(q), J.T @ weight, atol=1e-10
    )
    total = pin.computeTotalMass(loaded.model) - pin.computeTotalMass(model)
    assert total == pytest.approx(m, rel=1e-12)


def test_damping_and_friction_scaled(ur5):
    base = ftc.load_robot("ur5")
    base.damping = np.full(6, 0.4)
    base.coulomb_friction = np.full(6, 0.2)
    off = perturbed(base, damping_scale=1.05, friction_scale=0.0)
    np.testing.assert_allclose(off.damping, 0.42)
    np.testing.assert_array_equal(off.coulomb_friction, 0.0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"mass_scale": 0.0}, "mass_scale must be a finite number > 0"),
        ({"mass_scale": {"elbow": 2.0}}, "joint 'elbow', which the model"),
        ({"payload": (1.0, "gripper")}, "payload frame 'gripper' is not"),
        ({"payload": (-1.0, "tool0")}, "payload's mass"),
        ({"payload": 1.0}, r"payload must be \(mass, frame\)"),
        ({"damping_scale": -0.1}, "damping_scale must be a finite number"),
    ],
)
def test_bad_perturbations_are_named(ur5, kwargs, match):
    with pytest.raises(ftc.SettingError, match=match):
        perturbed(ur5, **kwargs)


def test_a_mismatched_plant_runs_on_the_engine(ur5):
    """The perturbed robot is an ordinary Robot: any loop takes it."""
    plant = perturbed(ur5, mass_scale=1.2, payload=(0.5, "tool0"))
    ctrl = ftc.IDC(ur5, Kp=50.0, Kd=25.0)
    from finite_time_ctrl.trajectories import Sinusoid

    ro = ftc.simulate(
        plant,
        ctrl,
        Sinusoid(ur5, amplitude=0.2, frequency=1.0),
        q_of(ur5),
        t_final=0.2,
        dt=1e-3,
    )
    assert ro.success
