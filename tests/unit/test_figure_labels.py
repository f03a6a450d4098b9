"""Axis labels of the table figures: words and a unit, never a column."""

from __future__ import annotations

import re

import pytest

from finite_time_ctrl.figure_labels import factor_label, metric_label
from finite_time_ctrl.study import METRICS
from finite_time_ctrl.units import LINEAR, ROTARY

UNIT = re.compile(r"\[[^\]]+\]$")


@pytest.mark.parametrize("column", [*METRICS, "saturation_fraction"])
def test_every_metric_has_words_and_a_unit(column):
    label = metric_label(column)
    assert UNIT.search(label), label
    assert column not in label


@pytest.mark.parametrize(
    ("column", "unit"),
    [
        ("rms_e", "[rad]"),
        ("final_abs_de", "[rad/s]"),
        ("peak_abs_tau", "[N m]"),
        ("t_peak_abs_tau", "[s]"),
        ("settling_time_1e-3", "[s]"),
    ],
)
def test_rotary_units(column, unit):
    assert metric_label(column).endswith(unit)


def test_a_prismatic_joint_adds_its_units():
    assert metric_label("rms_e", (ROTARY, LINEAR)).endswith("[rad or m]")
    assert metric_label("rms_tau", (LINEAR,)).endswith("[N]")
    assert "1e-4 m" in metric_label("settling_time_1e-4", (LINEAR,))


@pytest.mark.parametrize(
    ("name", "unit"),
    [
        ("plant.payload_mass", "[kg]"),
        ("initial.offset", "[rad]"),
        ("trajectory.duration", "[s]"),
        ("condition.disturbance", "[N m]"),
    ],
)
def test_factors_carry_their_unit(name, unit):
    assert factor_label(name).endswith(unit)


def test_a_factor_of_unknown_unit_is_named_without_one():
    assert factor_label("gain.k1") == "gain k1"
    assert metric_label("my_metric") == "my_metric"


@pytest.mark.parametrize(
    ("name", "laws", "label"),
    [
        ("gain.Kp", ("fidc",), "gain Kp [1/s²]"),
        ("gain.Kp", ("fidc", "idc", "pid"), "gain Kp [1/s²]"),
        ("gain.Ki", ("pid",), "gain Ki [1/s³]"),
        ("gain.a1", ("fidc", "cfpd"), "gain a1 [-]"),
        # CFPD+ is a torque-level law: its Kp is not FIDC's.
        ("gain.Kp", ("fidc", "cfpd"), "gain Kp [fidc: 1/s², cfpd: N m]"),
        ("gain.k1", ("ctsm",), "gain k1"),
        ("gain.Kp", ("fidc", "no_such_law"), "gain Kp"),
        ("gain.Kp", (), "gain Kp"),
    ],
)
def test_a_gain_has_the_unit_its_laws_declare(name, laws, label):
    assert factor_label(name, laws) == label


def test_declared_gain_units_name_gains_of_the_law():
    from finite_time_ctrl import registry

    for name, cls in registry.of("law").classes().items():
        assert set(cls.gain_units) <= set(cls.gain_names), name
