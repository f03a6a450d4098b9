"""What a URDF says that the parsers drop, and which joints it actuates.

Observed: ``<origin quat=...>`` was dropped without a word (honouring it
changed g(q) by 3 % and M(q) by 1 % on the file that uses it), unknown
joint attributes too, and ``<transmission>`` was ignored: a file that
actuates only its elbow got torque on both joints, silently. Messages
named the file by its basename, or (for M(q)) not at all.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.exceptions import ModelWarning, UnreadPhysicsWarning
from tests.unit._urdf import arm_urdf, write

ELBOW_ONLY = """
  <transmission name="t_elbow">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="elbow">
      <hardwareInterface>EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="m_elbow"><mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
"""


def test_a_quat_on_an_origin_is_named(tmp_path):
    text = arm_urdf().replace(
        '<origin xyz="0 0 -0.5"/>',
        '<origin xyz="0 0 -0.5" quat="0 0 0.7071068 0.7071068"/>',
    )
    path = write(tmp_path, text)
    with pytest.warns(UnreadPhysicsWarning) as record:
        ftc.load_robot(path)
    [w] = record
    message = str(w.message)
    assert message.startswith(f"{path}: no parser reads these")
    assert (
        "joint 'elbow': <origin quat='0 0 0.7071068 0.7071068'> (URDF "
        "orientations are rpy)" in message
    )


def test_unknown_attributes_and_elements_of_joints_and_inertials_are_named(
    tmp_path,
):
    text = (
        arm_urdf()
        .replace(
            '<dynamics damping="0"/>',
            '<dynamics damping="0" spring_stiffness="40"/><spring k="1"/>',
        )
        .replace('<mass value="1.0"/>', '<mass value="1.0" unit="kg"/>', 1)
    )
    path = write(tmp_path, text)
    with pytest.warns(UnreadPhysicsWarning) as record:
        ftc.load_robot(path)
    message = str(record[0].message)
    assert "joint 'shoulder': <dynamics spring_stiffness='40'>" in message
    assert "joint 'shoulder': <spring> (not a URDF element there)" in message
    assert "link 'upper': <mass unit='kg'>" in message


def test_a_file_of_the_specification_alone_warns_nothing(tmp_path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ftc.load_robot(
            write(tmp_path, arm_urdf(extra=ELBOW_ONLY)), actuation="all"
        )


@pytest.fixture
def elbow_only(tmp_path):
    return write(tmp_path, arm_urdf(extra=ELBOW_ONLY))


def test_an_unactuated_joint_is_named_and_gets_no_torque(elbow_only):
    with pytest.warns(ModelWarning, match=r"give joints 'shoulder' no"):
        robot = ftc.load_robot(elbow_only)
    assert robot.unactuated == ("shoulder",)
    assert robot.actuated.tolist() == [False, True]
    plant = ftc.PinocchioPlant(robot)
    q, v = np.array([[0.3, -0.2]]), np.zeros((1, 2))
    pushed = plant.step(q, v, np.array([[5.0, 1.0]]), 1e-3)
    free = plant.step(q, v, np.array([[0.0, 1.0]]), 1e-3)
    for a, b in zip(pushed, free):
        np.testing.assert_array_equal(a, b)  # bit for bit: no torque


def test_a_model_based_law_refuses_it_with_the_fix(elbow_only):
    with pytest.warns(ModelWarning):
        robot = ftc.load_robot(elbow_only)
    with pytest.raises(
        ftc.ModelError,
        match=r"FIDC computes a torque on every joint, but joints "
        r"'shoulder' of 'arm' have no actuator .* lock them "
        r"\(locked_joints=\['shoulder'\]; ftc: --lock shoulder\), or, if "
        r"the file's transmissions are incomplete, load the robot with "
        r"actuation='all'",
    ):
        ftc.FIDC(robot, Kp=10.0, Kd=5.0, a1=0.5)
    # Locked, the robot is the elbow alone; read as all actuated, both.
    locked = ftc.load_robot(elbow_only, locked_joints=["shoulder"])
    assert locked.fully_actuated
    ftc.FIDC(locked, Kp=10.0, Kd=5.0, a1=0.5)
    ftc.FIDC(
        ftc.load_robot(elbow_only, actuation="all"), Kp=10.0, Kd=5.0, a1=0.5
    )


def test_ftc_track_says_it_in_one_line_each(elbow_only, tmp_path, capsys):
    code = main(["track", str(elbow_only), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 2, err
    assert lines[0].startswith(f"ftc track: warning: {elbow_only}: its")
    assert "--lock shoulder" in lines[1] and "--actuation all" in lines[1]
    code = main(
        [
            "track",
            str(elbow_only),
            "--lock",
            "shoulder",
            "--t-final",
            "0.1",
            "--no-figures",
            "--out",
            str(tmp_path / "o"),
        ]
    )
    assert code == 0


def test_a_law_for_unactuated_joints_runs_with_them_unpushed(elbow_only):
    class ElbowOnly(ftc.Controller):
        handles_unactuated = True

        def batch_torques(
            self, q, v, q_d, v_d, a_d, state=None, *, t=0.0, dt=None, w=None
        ):
            return np.full_like(v, 2.0)

    with pytest.warns(ModelWarning):
        robot = ftc.load_robot(elbow_only)
    r = ftc.simulate(
        robot,
        ElbowOnly(robot),
        ftc.trajectories.Sinusoid(robot, 0.0, 1.0),
        [0.0, 0.0],
        t_final=0.05,
        dt=1e-3,
    )
    assert r.engine == "numpy"
    # The shoulder hangs from rest under gravity alone: its path is the
    # same as with zero torque on it.
    z = ftc.simulate(
        robot,
        type(
            "Zero",
            (ElbowOnly,),
            {
                "batch_torques": lambda self, q, v, *a, **k: (
                    np.where([False, True], 2.0, 0.0) * np.ones_like(v)
                )
            },
        )(robot),
        ftc.trajectories.Sinusoid(robot, 0.0, 1.0),
        [0.0, 0.0],
        t_final=0.05,
        dt=1e-3,
    )
    np.testing.assert_array_equal(r.q, z.q)


def test_messages_name_the_file_as_the_user_gave_it(tmp_path, monkeypatch):
    write(tmp_path, arm_urdf(ixx="-1"), name="bad.urdf")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ftc.ModelError, match=r"^bad\.urdf: link 'upper'"):
        ftc.load_robot(os.path.join(".", "bad.urdf"))
    # M(q) singular: a joint whose subtree has no inertia at all.
    heavy = arm_urdf(
        fore_inertial='<inertial><mass value="0"/><inertia ixx="0" ixy="0" '
        'ixz="0" iyy="0" iyz="0" izz="0"/></inertial>'
    )
    (tmp_path / "sub").mkdir()
    write(tmp_path / "sub", heavy, name="massless.urdf")
    with pytest.raises(ftc.ModelError) as info:
        ftc.load_robot("sub/massless.urdf")
    assert str(info.value).startswith("sub/massless.urdf: joint 'elbow'")


def test_mujoco_applies_no_torque_to_an_unactuated_joint(elbow_only):
    with pytest.warns(ModelWarning):
        robot = ftc.load_robot(elbow_only)
    plant = ftc.plants.MuJoCoPlant(robot)
    q, v = np.array([[0.3, -0.2]]), np.zeros((1, 2))
    pushed = plant.step(q, v, np.array([[5.0, 1.0]]), 1e-3)
    free = plant.step(q, v, np.array([[0.0, 1.0]]), 1e-3)
    for a, b in zip(pushed, free):
        np.testing.assert_array_equal(a, b)


_ROD = (
    '<inertial><origin xyz="0 0 -0.25"/><mass value="0.5"/><inertia '
    'ixx="{ixx}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/></inertial>'
)


@pytest.mark.parametrize(
    "ixx, i, needle",
    [
        ("0", "0.02", "principal moments of inertia [0.0, 0.02, 0.02]"),
        ("0", "0", "is moved by a joint and has mass 0.5 kg"),
    ],
    ids=["rod", "point mass"],
)
def test_mujoco_refuses_a_zero_principal_inertia_before_compiling(
    tmp_path, ixx, i, needle
):
    """Observed: MuJoCo's raw compile error was shown instead."""
    path = write(tmp_path, arm_urdf(fore_inertial=_ROD.format(ixx=ixx, i=i)))
    robot = ftc.load_robot(path)  # physical: the loader takes it
    with pytest.raises(ftc.ModelError) as info:
        ftc.plants.MuJoCoPlant(robot)
    message = str(info.value)
    assert message.startswith(f"{path}: link 'fore'")
    assert needle in message and "--plant pinocchio" in message
    assert "mjMINVAL" not in message and "fullinertia" not in message


def test_mujoco_names_the_joints_to_lock_in_both_forms():
    with pytest.raises(
        ftc.ModelError,
        match=r"'panda' has 'panda_finger_joint1' \(followed by the mimic "
        r"joint panda_finger_joint2\): lock them \(locked_joints="
        r"\['panda_finger_joint1'\]; ftc: --lock panda_finger_joint1",
    ):
        ftc.plants.MuJoCoPlant(ftc.load_robot("panda"))


def test_an_undefined_world_link_says_how_to_fix_it(tmp_path):
    text = arm_urdf(
        extra='<joint name="fix" type="fixed"><parent link="world"/>'
        '<child link="base"/></joint>'
    )
    path = write(tmp_path, text)
    with pytest.raises(
        ftc.ModelError,
        match=r"its parent link 'world' is not defined in the file: .* add "
        r'<link name="world"/> to the file',
    ):
        ftc.load_robot(path)
