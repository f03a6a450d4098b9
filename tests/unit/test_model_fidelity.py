"""The model Pinocchio builds has the URDF's inertias.

urdfdom drops an ``<inertial>`` whose numbers it cannot parse, although
Python's ``float`` and our XML checks accept them: a 1000 kg link loaded
as 0 kg. NaN in an origin was reported as "moves no mass"; negative
damping (energy injection) was accepted.
"""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.exceptions import ModelError
from tests.unit._urdf import arm_urdf, write

_INERTIAL = (
    '<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>'
    '<inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="{izz}"/>'
    "</inertial>"
)


def _inertial(mass="1.0", xyz="0 0 -0.25", rpy="0 0 0", izz="0.02"):
    return _INERTIAL.format(mass=mass, xyz=xyz, rpy=rpy, izz=izz)


@pytest.mark.parametrize("mass", [" 1000 ", "1_000", "1000 "])
def test_a_mass_pinocchio_drops_is_refused(tmp_path, mass):
    path = write(tmp_path, arm_urdf(upper_inertial=_inertial(mass=mass)))
    with pytest.raises(ModelError) as info:
        ftc.load_robot(path)
    message = str(info.value)
    assert "link 'upper'" in message
    assert "URDF says mass 1000" in message
    assert "Pinocchio's model has mass 0" in message
    assert "\n" not in message


def test_a_plain_mass_with_a_rotated_inertial_loads_unchanged(tmp_path):
    # An off-axis, rotated <inertial> composes exactly as Pinocchio does.
    upper = _inertial(mass="1000", xyz="0.1 0.02 -0.25", rpy="0.3 -0.2 1.1")
    path = write(tmp_path, arm_urdf(upper_inertial=upper))
    robot = ftc.load_robot(path)
    assert robot.model.inertias[1].mass == 1000.0
    np.testing.assert_allclose(
        robot.model.inertias[1].lever, [0.1, 0.02, -0.25], rtol=0, atol=1e-15
    )


@pytest.mark.parametrize("field", [{"xyz": "nan 0 -0.25"}, {"rpy": "0 inf 0"}])
def test_nan_in_an_inertial_origin_names_the_origin(tmp_path, field):
    path = write(tmp_path, arm_urdf(upper_inertial=_inertial(**field)))
    with pytest.raises(ModelError, match=r"link 'upper'.*<origin.*finite"):
        ftc.load_robot(path)


def test_nan_in_a_joint_origin_names_the_origin(tmp_path):
    text = arm_urdf().replace(
        '<origin xyz="0 0 -0.5"/>', '<origin xyz="0 0 nan"/>'
    )
    path = write(tmp_path, text)
    with pytest.raises(ModelError, match=r"joint 'elbow'.*<origin.*finite"):
        ftc.load_robot(path)


@pytest.mark.parametrize(
    "dynamics, key",
    [('damping="-5"', "damping"), ('damping="0" friction="-1"', "friction")],
)
def test_negative_damping_or_friction_is_refused(tmp_path, dynamics, key):
    text = arm_urdf().replace(
        '<dynamics damping="0"/>', f"<dynamics {dynamics}/>"
    )
    path = write(tmp_path, text)
    with pytest.raises(ModelError, match=rf"joint 'shoulder'.*{key}.*>= 0"):
        ftc.load_robot(path)


def test_negative_damping_is_a_warning_when_not_strict(tmp_path):
    path = write(tmp_path, arm_urdf(damping="-5"))
    with pytest.warns(ftc.exceptions.ModelWarning, match="damping"):
        robot = ftc.load_robot(path, strict=False)
    assert robot.model.damping[0] == -5.0


def test_nan_damping_is_refused_even_when_not_strict(tmp_path):
    text = arm_urdf(damping="nan")
    path = write(tmp_path, text)
    with pytest.raises(ModelError, match=r"damping=nan.*finite"):
        ftc.load_robot(path, strict=False)


@pytest.mark.parametrize(
    "upper",
    [
        _inertial(izz="1e308"),  # principal moments overflowed in eigvalsh
        _inertial(xyz="0 0 1e200"),  # m c^2 overflows: inertia about joint
    ],
)
def test_huge_inertial_numbers_are_a_model_error(tmp_path, upper):
    """Found by tests/property: overflow raised FloatingPointError."""
    path = write(tmp_path, arm_urdf(upper_inertial=upper))
    with pytest.raises(ModelError):
        ftc.load_robot(path)


def test_a_tiny_rotation_of_the_inertial_loads(tmp_path):
    """Found by tests/property: R I R^T underflowed under strict errors."""
    path = write(
        tmp_path, arm_urdf(upper_inertial=_inertial(rpy="0 0 1e-160"))
    )
    robot = ftc.load_robot(path)
    assert robot.model.inertias[1].mass == 1.0
