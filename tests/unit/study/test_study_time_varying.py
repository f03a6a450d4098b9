"""Quantization, measurement delay, time-varying disturbances and wrong
friction as study factors: built from the factor's value, per member."""

from __future__ import annotations

import numpy as np
import pytest

from finite_time_ctrl.disturbances import TorqueDisturbance
from finite_time_ctrl.exceptions import SettingError
from finite_time_ctrl.sensors import MeasurementDelay, Quantization
from finite_time_ctrl.study import Factor, Study, run_study
from finite_time_ctrl.study._build import pipeline_for, plant_for


def _study(*factors, seeds=2):
    return Study(
        robot="paper_2dof",
        controllers={"idc": {"Kp": 50.0, "Kd": 25.0}},
        factors=factors,
        trajectory={"kind": "paper"},
        t_final=0.2,
        dt=1e-3,
        seeds=seeds,
        seed=3,
    )


@pytest.mark.parametrize(
    ("name", "value", "where", "cls", "setting"),
    [
        ("quantization", 4096, "sensor", Quantization, ("step", 1.534e-3)),
        ("measurement_delay", 3, "sensor", MeasurementDelay, ("periods", 3)),
        (
            "disturbance_sine",
            2.0,
            "disturbance",
            TorqueDisturbance,
            ("kind", "sine"),
        ),
        (
            "disturbance_impulse",
            2.0,
            "disturbance",
            TorqueDisturbance,
            ("kind", "impulse"),
        ),
        (
            "disturbance_random",
            2.0,
            "disturbance",
            TorqueDisturbance,
            ("kind", "random"),
        ),
    ],
)
def test_a_condition_factor_gives_the_member_a_stage(
    paper_arm, name, value, where, cls, setting
):
    study = _study(Factor(f"condition.{name}", values=(0.0, value)))
    members = study.members().to_dict("records")
    plain, conditioned = (m for m in members if m["seed"] == 0)
    pipeline, disturbance = pipeline_for(study, plain, paper_arm)
    assert pipeline.sensor.is_identity and disturbance is None
    pipeline, disturbance = pipeline_for(study, conditioned, paper_arm)
    stage = pipeline.sensor if where == "sensor" else disturbance
    assert isinstance(stage, cls)
    got = np.atleast_1d(getattr(stage, setting[0]))[0]
    if isinstance(setting[1], float):
        np.testing.assert_allclose(got, setting[1], rtol=1e-3)
    else:
        assert got == setting[1]


def test_random_disturbances_differ_between_seeds_not_controllers():
    study = Study(
        robot="paper_2dof",
        controllers={
            "idc": {"Kp": 50.0, "Kd": 25.0},
            "fidc": {"Kp": 50.0, "Kd": 25.0, "a1": 0.5},
        },
        factors=(Factor("condition.disturbance_random", values=(2.0,)),),
        trajectory={"kind": "paper"},
        t_final=0.2,
        dt=1e-3,
        seeds=2,
        seed=3,
    )
    import finite_time_ctrl as ftc

    robot = ftc.load_robot("paper_2dof")
    draws = {}
    for m in study.members().to_dict("records"):
        _, disturbance = pipeline_for(study, m, robot)
        draws[(m["controller"], m["seed"])] = disturbance.torque_at(0.123)
    # Common random numbers: one draw per seed, whatever the controller.
    np.testing.assert_array_equal(draws[("idc", 0)], draws[("fidc", 0)])
    assert not np.allclose(draws[("idc", 0)], draws[("idc", 1)])


def test_wrong_friction_is_a_plant_the_controller_does_not_know(paper_arm):
    study = _study(
        Factor("plant.viscous_friction", values=(0.5,)),
        Factor("plant.coulomb_friction", values=(0.2,)),
    )
    member = study.members().to_dict("records")[0]
    plant = plant_for(study, study.plant_key(member))
    np.testing.assert_array_equal(plant.robot.damping, paper_arm.damping + 0.5)
    np.testing.assert_array_equal(
        plant.robot.coulomb_friction, paper_arm.coulomb_friction + 0.2
    )
    pipeline, _ = pipeline_for(study, member, paper_arm)
    np.testing.assert_array_equal(
        pipeline.law.robot.damping, paper_arm.damping
    )


def test_unknown_friction_slows_the_tracking_it_does_not_compensate():
    """An uncompensated viscous friction of 20 N m s/rad (the paper's
    reference moves at ~1 rad/s: ~20 N m against torques of tens of N m)
    is a disturbance IDC's PD must hold: the error at least doubles."""
    table = run_study(
        _study(Factor("plant.viscous_friction", values=(0.0, 20.0)), seeds=1),
        "in-process",
    )
    assert table["success"].all()
    rms = table.groupby("plant.viscous_friction")["rms_e"].max()
    assert rms[20.0] > 2 * rms[0.0]


def test_a_negative_friction_is_a_failed_member_naming_it():
    table = run_study(
        _study(Factor("plant.coulomb_friction", values=(-1.0,)), seeds=1),
        "in-process",
    )
    assert not table["success"].any()
    assert table["message"].str.contains("plant.coulomb_friction").all()


def test_a_fractional_quantization_is_refused(paper_arm):
    study = _study(Factor("condition.quantization", values=(10.5,)))
    member = study.members().to_dict("records")[0]
    with pytest.raises(SettingError, match="whole number >= 0"):
        pipeline_for(study, member, paper_arm)
