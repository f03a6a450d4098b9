"""Coulomb friction from the URDF and armature at load time."""

from __future__ import annotations

import pickle

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.exceptions import ModelError, ShapeError
from finite_time_ctrl.trajectories import Sinusoid
from tests import closed_form as cf

from ._urdf import arm_urdf, write

# Eq. (15) entries are O(10); Pinocchio's recursions add a few tens of
# round-offs of 2.2e-16 each (as tests/unit/test_robot.py).
TOL_EQ15 = 1e-12


def _friction_arm(tmp_path, friction="0.5"):
    # Both joints get <dynamics friction>, as the xArm6 file declares.
    text = arm_urdf().replace(
        '<dynamics damping="0"/>',
        f'<dynamics damping="0" friction="{friction}"/>',
    )
    text = text.replace(
        '<limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>'
        "\n  </joint>",
        '<limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>'
        f'<dynamics friction="{friction}"/>\n  </joint>',
    )
    return ftc.load_robot(write(tmp_path, text))


def test_urdf_coulomb_friction_is_read_not_dropped(tmp_path):
    robot = _friction_arm(tmp_path, "0.5")
    np.testing.assert_array_equal(robot.coulomb_friction, [0.5, 0.5])
    assert not robot.coulomb_friction.flags.writeable


def test_friction_enters_both_directions_as_the_regularised_model(
    tmp_path, rng
):
    robot = _friction_arm(tmp_path, "0.5")
    bare = _friction_arm(tmp_path, "0")
    vs = robot.coulomb_velocity
    for _ in range(20):
        q = rng.uniform(-2, 2, 2)
        v = rng.uniform(-0.05, 0.05, 2)  # across the regularised band
        a = rng.uniform(-5, 5, 2)
        # The friction torque is 0.5 tanh(v / v_s), written independently.
        expected = 0.5 * np.tanh(v / vs)
        np.testing.assert_allclose(
            robot.inverse_dynamics(q, v, a) - bare.inverse_dynamics(q, v, a),
            expected,
            rtol=0,
            atol=1e-13,  # round-off of an O(10) RNEA
        )
        tau = robot.inverse_dynamics(q, v, a)
        np.testing.assert_allclose(
            robot.forward_dynamics(q, v, tau), a, rtol=0, atol=1e-11
        )


def test_friction_dissipates_energy_in_the_plant(tmp_path):
    """Unforced, friction can only remove energy: T + V never increases.

    The RK4 plant conserves the energy of the frictionless arm to its
    truncation error; the bound below is that error, measured on the
    frictionless control run, times 10.
    """
    dt, n = 1e-3, 400

    def energies(robot):
        plant = ftc.PinocchioPlant(robot)
        model, data = robot.model, robot.data
        q, v = np.array([[0.8, -0.4]]), np.zeros((1, 2))
        out = []
        for _ in range(n):
            out.append(
                pin.computeKineticEnergy(model, data, q[0], v[0])
                + pin.computePotentialEnergy(model, data, q[0])
            )
            q, v = plant.step(q, v, np.zeros((1, 2)), dt)
        return np.array(out)

    drift = np.abs(np.diff(energies(_friction_arm(tmp_path, "0")))).max()
    with_friction = energies(_friction_arm(tmp_path, "0.5"))
    assert np.all(np.diff(with_friction) <= 10 * drift + 1e-15)
    # ... and it removes a visible amount over 0.4 s of swinging.
    assert with_friction[-1] < with_friction[0] - 1e-2


def test_compensation_can_be_turned_off_for_mismatch_studies(tmp_path):
    plant = _friction_arm(tmp_path, "0.5")
    model_on = _friction_arm(tmp_path, "0.5")
    model_off = _friction_arm(tmp_path, "0.5")
    model_off.coulomb_friction = 0.0
    traj = Sinusoid(plant, 0.3, 2.0)
    q0 = traj(0.0).q

    def error(ctrl_robot):
        ctrl = ftc.IDC(ctrl_robot, Kp=100.0, Kd=20.0)
        r = ftc.simulate(plant, ctrl, traj, q0, t_final=1.0, dt=1e-3)
        return np.abs(r.e[500:]).max()

    on, off = error(model_on), error(model_off)
    # Uncompensated friction 0.5 N m through an acceleration feedback of
    # Kp = 100 on an inertia ~0.1 kg m^2 leaves ~0.5 / (0.1 * 100) = 5e-2
    # rad at worst; compensated, only the sampling floor remains.
    assert off > 1e-3
    assert on < 0.1 * off


def test_friction_must_be_finite_and_non_negative(paper_arm):
    with pytest.raises(ModelError, match=r"coulomb_friction\[1\]=-1.0"):
        paper_arm.coulomb_friction = [0.0, -1.0]
    with pytest.raises(ModelError, match="coulomb_velocity must be"):
        paper_arm.coulomb_velocity = 0.0


def test_friction_survives_pickling(tmp_path):
    robot = _friction_arm(tmp_path, "0.5")
    robot.coulomb_velocity = 0.02
    back = pickle.loads(pickle.dumps(robot))
    np.testing.assert_array_equal(back.coulomb_friction, [0.5, 0.5])
    assert back.coulomb_velocity == 0.02


# --- armature -------------------------------------------------------------
ARMATURE = np.array([0.3, 0.05])  # [kg m^2]


def test_armature_adds_to_the_closed_form_mass_matrix(rng):
    robot = ftc.load_robot("paper_2dof", armature=ARMATURE)
    np.testing.assert_array_equal(robot.model.armature, ARMATURE)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 2)
        expected = cf.mass_matrix(q) + np.diag(ARMATURE)
        np.testing.assert_allclose(
            robot.mass_matrix(q), expected, rtol=0, atol=TOL_EQ15
        )


def test_armature_enters_every_dynamics_call(rng):
    robot = ftc.load_robot("paper_2dof", armature=ARMATURE)
    for _ in range(10):
        q, v = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2)
        a = rng.uniform(-5, 5, 2)
        # Eq. (15) with the armature on M's diagonal.
        tau = (
            (cf.mass_matrix(q) + np.diag(ARMATURE)) @ a
            + cf.coriolis_matrix(q, v) @ v
            + cf.gravity(q)
        )
        np.testing.assert_allclose(
            robot.inverse_dynamics(q, v, a), tau, rtol=0, atol=1e-11
        )
        # One state and a batch (abaInParallel on a ModelPool) alike.
        np.testing.assert_allclose(
            robot.forward_dynamics(q, v, tau), a, rtol=0, atol=1e-11
        )
        batch = robot.forward_dynamics(
            np.tile(q, (3, 1)), np.tile(v, (3, 1)), np.tile(tau, (3, 1))
        )
        np.testing.assert_allclose(batch, np.tile(a, (3, 1)), atol=1e-11)


def test_armature_scalar_and_pickling():
    robot = ftc.load_robot("paper_2dof", armature=0.1)
    np.testing.assert_array_equal(robot.armature, [0.1, 0.1])
    back = pickle.loads(pickle.dumps(robot))
    np.testing.assert_array_equal(back.armature, [0.1, 0.1])


@pytest.mark.parametrize(
    "value, error, pattern",
    [
        ([0.1, 0.2, 0.3], ShapeError, r"armature has shape \(3,\)"),
        ([0.1, -0.2], ModelError, r"armature\[1\]=-0.2"),
        ([0.1, np.nan], ModelError, r"must lie in \[0, 1e\+09\] \[kg m\^2\]"),
    ],
)
def test_bad_armature_is_refused_naming_it(value, error, pattern):
    with pytest.raises(error, match=pattern):
        ftc.load_robot("paper_2dof", armature=value)


def test_cli_accepts_armature_and_refuses_a_negative_one(tmp_path, capsys):
    from finite_time_ctrl.cli import main

    out = tmp_path / "o"
    argv = ["track", "paper_2dof", "--armature", "0.3,0.05", "--no-figures"]
    assert main([*argv, "--t-final", "0.01", "--out", str(out)]) == 0
    assert main([*argv[:2], "--armature", "-1", "--out", str(out)]) == 2
    assert "armature" in capsys.readouterr().err
