"""Built-in scenario magnitudes scale with the robot.

They were one set for every robot (2 N m disturbances, 0.5 N m Coulomb
friction), sized for joints of about 1 kg m^2: on the Panda's wrist
friction alone held joints 5-7 under every law.
"""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.comparison import SCENARIOS, scenarios_for
from finite_time_ctrl.comparison.builtin import robot_scales


@pytest.fixture(scope="module")
def paper_arm():
    return ftc.load_robot("paper_2dof")


@pytest.fixture(scope="module")
def panda():
    return ftc.load_robot("panda", locked_joints=["panda_finger_joint1"])


def test_the_paper_arm_keeps_the_documented_magnitudes(paper_arm):
    sized = scenarios_for(paper_arm)
    for name, s in SCENARIOS.items():
        assert sized[name].factors == s.factors, name
        assert sized[name].disturbance == s.disturbance, name
        assert sized[name].description == s.description, name


def test_torques_follow_the_least_inertial_joint_payloads_the_mass(
    paper_arm, panda
):
    inertia, mass = robot_scales(panda)
    ref_inertia, ref_mass = robot_scales(paper_arm)
    # The Panda's joint 7: M_77 at neutral, against the paper's elbow.
    M = panda.mass_matrix(panda.neutral())
    assert inertia == pytest.approx(M[6, 6], rel=1e-15)
    sized = scenarios_for(panda)
    ratio = inertia / ref_inertia
    assert sized["disturbance"].factors["condition.disturbance"] == (
        pytest.approx(2.0 * ratio, rel=1e-12)
    )
    assert sized["friction"].factors["plant.coulomb_friction"] == (
        pytest.approx(0.5 * ratio, rel=1e-12)
    )
    assert sized["disturbance_impulse"].disturbance["amplitude"] == (
        pytest.approx(10.0 * ratio, rel=1e-12)
    )
    low, high = sized["payload"].factors["plant.payload_mass"]["uniform"]
    assert (low, high) == (0.0, pytest.approx(mass / ref_mass, rel=1e-12))
    # Noise, quantization and delays are not torques: unchanged.
    for name in ("noise", "velocity_noise", "quantization", "delay"):
        assert sized[name].factors == SCENARIOS[name].factors
    # The same acceleration of the least inertial joint as on the paper's.
    d = sized["disturbance"].factors["condition.disturbance"]
    assert d / inertia == pytest.approx(2.0 / ref_inertia, rel=1e-12)
    assert np.isfinite(d)


def test_list_scenarios_states_the_values_for_the_robot(capsys):
    assert (
        main(
            [
                "compare",
                "--robot",
                "panda",
                "--lock",
                "panda_finger_joint1",
                "--list-scenarios",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    first, *rows = out.splitlines()
    assert first.startswith(
        "for panda: torques sized for its least "
        "inertial joint (smallest M_jj 0.00668 kg m^2"
    )
    disturbance = next(r for r in rows if r.startswith("disturbance "))
    assert "a constant 0.0216 N m on every joint" in disturbance
