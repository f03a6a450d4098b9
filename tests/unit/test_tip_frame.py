"""The arm's tip: the frame payloads and end-effector traces default to."""

from __future__ import annotations

import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.tip_frame import tip_frame

_INERTIAL = """
    <inertial><mass value="1"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/>
    </inertial>"""

# A two-link arm whose deepest joint is a mimic joint (a rotor carried by
# the last link): the tip is the last driven link's far end, not the rotor.
_MIMIC_DEEPEST = f"""<robot name="mimic_tip">
  <link name="base"/>
  <link name="link1">{_INERTIAL}</link>
  <link name="link2">{_INERTIAL}</link>
  <link name="rotor">{_INERTIAL}</link>
  <link name="flange"/>
  <link name="near"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 -1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <joint name="rotor_joint" type="revolute">
    <parent link="link2"/><child link="rotor"/>
    <origin xyz="0 0 -0.1"/><axis xyz="0 1 0"/>
    <mimic joint="joint2" multiplier="2"/>
    <limit lower="-6" upper="6" effort="100" velocity="20"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="link2"/><child link="flange"/><origin xyz="0 0 -0.8"/>
  </joint>
  <joint name="near_joint" type="fixed">
    <parent link="link2"/><child link="near"/><origin xyz="0 0 -0.2"/>
  </joint>
</robot>
"""


@pytest.mark.parametrize(
    "name, locked, tip",
    [
        # link2's far end, 1.26 m from the elbow; the rotor's mimic joint
        # is as deep as the elbow.
        ("paper_2dof", (), "tool"),
        # The hand's tool centre point, 0.21 m past joint 7's origin.
        ("panda", ("panda_finger_joint1",), "panda_hand_tcp"),
        # ee_link and tool0 both sit 0.0823 m out: the later-declared
        # flange wins the tie.
        ("ur5", (), "tool0"),
    ],
)
def test_the_tip_of_shipped_arms(name, locked, tip):
    assert tip_frame(ftc.load_robot(name, locked_joints=locked)) == tip


def test_a_deeper_mimic_joint_is_passed_over(tmp_path):
    path = tmp_path / "mimic_tip.urdf"
    path.write_text(_MIMIC_DEEPEST)
    robot = ftc.load_robot(path)
    assert robot.has_mimic
    # flange (0.8 m) beats near (0.2 m) and link2 itself (0 m).
    assert tip_frame(robot) == "flange"
