"""Each malformed URDF is rejected with an error naming its culprit."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.exceptions import ModelError, ModelWarning
from finite_time_ctrl.validation import inertia_violation

from ._urdf import arm_urdf, write

# (case id, changes to the arm, regex the message must match). Each regex
# names the culprit (link or joint) and the rule it breaks.
MALFORMED = [
    ("negative mass", dict(mass="-1"), r"link 'upper' has mass -1\.0.*>= 0"),
    ("nan mass", dict(mass="nan"), r"link 'upper' has mass nan"),
    (
        "mass not a number",
        dict(mass="abc"),
        r"link 'upper'.*mass value='abc'.*not a number",
    ),
    (
        "triangle inequality",
        dict(ixx="0.5"),
        r"link 'upper'.*triangle inequality",
    ),
    (
        "negative inertia",
        dict(ixx="-0.02"),
        r"link 'upper'.*positive semi-definite",
    ),
    (
        "zero axis",
        dict(shoulder_axis="0 0 0"),
        r"joint 'shoulder' has axis \[0\.0, 0\.0, 0\.0\].*unit vector",
    ),
    (
        "axis not unit",
        dict(shoulder_axis="0 2 0"),
        r"joint 'shoulder' has axis .* norm 2.*unit vector",
    ),
    (
        "limits reversed",
        dict(lower="1", upper="-1"),
        r"joint 'shoulder' has lower limit 1\.0 > upper limit -1\.0",
    ),
    (
        "negative effort",
        dict(effort="-5"),
        r"joint 'shoulder' has effort limit -5\.0; must be >= 0",
    ),
    (
        "unknown joint type",
        dict(elbow_type="hinge"),
        r"joint 'elbow' has unknown type 'hinge'; URDF joint types are",
    ),
    (
        "dangling parent",
        dict(elbow_parent="ghost"),
        r"joint 'elbow': its parent link 'ghost' is not defined",
    ),
    (
        "missing inertial on the end link",
        dict(fore_inertial=""),
        r"joint 'elbow' moves no mass.*link 'fore' missing",
    ),
    (
        "massless link with inertia",
        dict(mass="0"),
        r"link 'upper' has mass 0 but a non-zero inertia",
    ),
    (
        "floating base",
        dict(shoulder_type="floating"),
        r"joint 'shoulder' is a FreeFlyer joint.*fixed-base manipulators",
    ),
    (
        "planar base",
        dict(shoulder_type="planar"),
        r"joint 'shoulder' is a Planar joint.*fixed-base",
    ),
    (
        "mimic of nothing",
        dict(
            extra=(
                '<link name="rotor"/>'
                '<joint name="rotor_joint" type="revolute">'
                '<parent link="upper"/><child link="rotor"/>'
                '<axis xyz="0 1 0"/>'
                '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
                '<mimic joint="wrist"/></joint>'
            )
        ),
        r"joint 'rotor_joint' mimics 'wrist', which is not a joint",
    ),
]

# Edits of the valid arm's text that the knobs above cannot express.
_ARM = arm_urdf()
EDITED = [
    (
        "robot without name",
        _ARM.replace('<robot name="arm">', "<robot>"),
        r"<robot> has no name attribute",
    ),
    (
        "link defined twice",
        _ARM.replace('<link name="fore">', '<link name="upper">'),
        r"link 'upper' is defined twice",
    ),
    (
        "joint without child",
        _ARM.replace('<child link="fore"/>', ""),
        r"joint 'elbow' has no <child link=\.\.\.> element",
    ),
    (
        "link with two parents",
        _ARM.replace(
            '<parent link="upper"/><child link="fore"/>',
            '<parent link="base"/><child link="upper"/>',
        ),
        r"link 'upper' is the child of two joints, 'shoulder' and 'elbow'",
    ),
    (
        "cycle",
        _ARM.replace(
            '<parent link="base"/><child link="upper"/>',
            '<parent link="fore"/><child link="upper"/>',
        ),
        r"links 'upper', 'fore' are not connected to the root link 'base'",
    ),
    (
        "revolute without limit",
        _ARM.replace(
            '<limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>'
            "\n  </joint>",
            "</joint>",
        ),
        r"joint 'elbow' is revolute but has no <limit>",
    ),
    (
        "inertia lacks izz",
        _ARM.replace('iyz="0" izz="0.02"/>', 'iyz="0"/>', 1),
        r"link 'upper': <inertia> lacks the required attribute 'izz'",
    ),
    (
        "origin of two numbers",
        _ARM.replace('<origin xyz="0 0 -0.5"/>', '<origin xyz="0 -0.5"/>'),
        r"joint 'elbow': <origin xyz='0 -0.5'> must be three numbers",
    ),
]


def test_the_template_itself_is_valid(tmp_path):
    robot = ftc.load_robot(write(tmp_path, arm_urdf()))
    assert (robot.nq, robot.nv) == (2, 2)


@pytest.mark.parametrize(
    "changes, pattern",
    [c[1:] for c in MALFORMED],
    ids=[c[0] for c in MALFORMED],
)
def test_malformed_urdf_is_rejected_naming_the_culprit(
    tmp_path, changes, pattern
):
    path = write(tmp_path, arm_urdf(**changes))
    with pytest.raises(ModelError, match=pattern) as info:
        ftc.load_robot(path)
    # One line, no backend traceback text.
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    "text, pattern",
    [c[1:] for c in EDITED],
    ids=[c[0] for c in EDITED],
)
def test_structurally_broken_urdf_is_rejected(tmp_path, text, pattern):
    assert text != _ARM  # the edit applied
    with pytest.raises(ModelError, match=pattern):
        ftc.load_robot(write(tmp_path, text))


def test_each_malformed_case_has_its_own_message(tmp_path):
    messages = set()
    texts = [arm_urdf(**c) for _, c, _ in MALFORMED]
    texts += [text for _, text, _ in EDITED]
    for text in texts:
        path = write(tmp_path, text, f"{len(messages)}.urdf")
        with pytest.raises(ModelError) as info:
            ftc.load_robot(path)
        text = str(info.value).replace(str(path), "").replace(path.name, "")
        messages.add(text)
    assert len(messages) == len(MALFORMED) + len(EDITED)


def test_malformed_xml_gives_line_and_column(tmp_path):
    path = write(tmp_path, arm_urdf().replace("</robot>", "</rbt>"))
    with pytest.raises(ModelError, match=r"malformed XML at line \d+"):
        ftc.load_robot(path)


def test_malformed_xml_prints_nothing_from_cpp(tmp_path, capfd):
    path = write(tmp_path, arm_urdf(elbow_type="hinge"))
    with pytest.raises(ModelError):
        ftc.load_robot(path)
    out, err = capfd.readouterr()
    assert "urdfdom" not in err and "Error:" not in err


def test_cpp_diagnostics_are_captured_not_printed(capfd):
    import os

    from finite_time_ctrl.loading import _captured_stderr, _first_error

    with _captured_stderr() as log:
        os.write(2, b"Error:   Joint [j] is broken\n   at line 1\n")
    assert _first_error(log) == "Joint [j] is broken"
    assert "broken" not in capfd.readouterr().err


def test_model_without_moving_joint_is_rejected(tmp_path):
    text = _ARM.replace('type="revolute"', 'type="fixed"')
    with pytest.raises(ModelError, match=r"no moving joint \(nv=0\)"):
        ftc.load_robot(write(tmp_path, text))


def test_missing_file_is_robot_not_found(tmp_path):
    with pytest.raises(ftc.RobotNotFoundError, match="URDF file not found"):
        ftc.load_robot(tmp_path / "nope.urdf")


def test_strict_false_warns_and_loads_a_soft_failure(tmp_path):
    path = write(tmp_path, arm_urdf(shoulder_axis="0 2 0"))
    with pytest.warns(ModelWarning, match="strict=False"):
        robot = ftc.load_robot(path, strict=False)
    # Pinocchio normalises the axis: the model equals the unit-axis one.
    good = ftc.load_robot(write(tmp_path, arm_urdf(), "good.urdf"))
    q = np.array([0.3, -0.4])
    np.testing.assert_allclose(
        robot.mass_matrix(q), good.mass_matrix(q), rtol=1e-12
    )


def test_strict_false_does_not_waive_a_non_number(tmp_path):
    path = write(tmp_path, arm_urdf(mass="abc"))
    with pytest.raises(ModelError, match="not a number"):
        ftc.load_robot(path, strict=False)


def test_negative_mass_pin_model_is_rejected():
    # Pinocchio accepts it silently; load_robot must not.
    model = pin.buildSampleModelManipulator()
    model.inertias[3] = pin.Inertia(
        -1.0, np.zeros(3), np.diag([0.1, 0.1, 0.1])
    )
    with pytest.raises(ModelError, match="joint .* has mass -1"):
        ftc.load_robot(model)


def test_floating_base_pin_model_is_refused_by_robot_too():
    model = pin.buildSampleModelHumanoidRandom()
    with pytest.raises(ModelError, match="lock the base"):
        ftc.Robot(model)


def test_inertia_violation_accepts_the_rounding_tolerance():
    # A thin rod: I1 ~ 0, I2 = I3. Rounded to 5 digits the triangle
    # inequality fails by 1e-6 of the trace; that is rounding, accepted.
    rod = np.diag([0.0, 0.08333, 0.083331])
    assert inertia_violation(rod) == ""
    assert "triangle" in inertia_violation(np.diag([0.0, 0.05, 0.08333]))
