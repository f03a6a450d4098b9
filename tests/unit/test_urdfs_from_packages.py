"""URDFs from anywhere: arm files that ship inside PyPI packages.

Files no one here wrote, from the wheels of three test dependencies
(``pyproject.toml``'s ``test`` extra; nothing is downloaded at run time):

- ``pybullet`` 3.2.7, ``pybullet_data/``: Bullet's example robots;
- ``rtb-data`` 2.0.0, ``rtbdata/xacro/``: the Robotics Toolbox's copies
  of ROS-Industrial descriptions (ABB, KUKA, Lynxmotion, Unimation);
- ``mujoco``, ``mujoco/testdata/model.urdf``.

Each must give a robot, or one library error that starts with the file's
path and says what is wrong; warnings are library warnings that name the
file. Every robot that loads (strictly, or with ``strict=False`` for those
refused) has the M(q) and g(q) MuJoCo computes from the same file,
wherever MuJoCo accepts it: the dynamics are right, only the edges were
not (meshes from another machine, a relative ``file://``, ignored
attributes).
"""

from __future__ import annotations

import importlib.util
import os
import warnings

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.exceptions import WARNINGS

#: (package, folder inside it, file, what loading it strictly gives):
#: "loads", or the start of the refusal's reason.
FILES = [
    ("pybullet_data", "", "kuka_iiwa/model.urdf", "loads"),
    ("pybullet_data", "", "kuka_iiwa/model_vr_limits.urdf", "loads"),
    ("pybullet_data", "", "franka_panda/panda.urdf", "link 'panda_link8'"),
    ("pybullet_data", "", "xarm/xarm6_robot.urdf", "link 'link2'"),
    ("pybullet_data", "", "xarm/xarm6_with_gripper.urdf", "link 'link2'"),
    ("pybullet_data", "", "TwoJointRobot_w_fixedJoints.urdf", "link 'link_1'"),
    (
        "pybullet_data",
        "",
        "TwoJointRobot_wo_fixedJoints.urdf",
        "link 'link_1'",
    ),
    ("pybullet_data", "", "pendulum5.urdf", "loads"),
    ("pybullet_data", "", "cartpole.urdf", "loads"),
    ("pybullet_data", "", "pr2_gripper.urdf", "loads"),
    (
        "rtbdata",
        "xacro",
        "abb_irb140_description/urdf/irb140.urdf",
        "no link has an <inertial>",
    ),
    (
        "rtbdata",
        "xacro",
        "kuka_description/kuka_kr120/urdf/kr120r2500pro.urdf",
        "loads",
    ),
    (
        "rtbdata",
        "xacro",
        "kuka_description/kuka_kr16/urdf/kr16_2.urdf",
        "loads",
    ),
    (
        "rtbdata",
        "xacro",
        "kuka_description/kuka_kr210/urdf/kr210l150.urdf",
        "loads",
    ),
    (
        "rtbdata",
        "xacro",
        "kuka_description/kuka_lbr_iiwa/urdf/lbr_iiwa_14_r820.urdf",
        "no link has an <inertial>",
    ),
    (
        "rtbdata",
        "xacro",
        "lynxmotion_al5d_description/urdf/al5d_robot.urdf",
        "the mass matrix M(q) is not positive definite",
    ),
    (
        "rtbdata",
        "xacro",
        "unimation_puma560_description/urdf/puma560_robot.urdf",
        "no link has an <inertial>",
    ),
    ("mujoco", "testdata", "model.urdf", "no link has an <inertial>"),
]

#: M(q) and g(q) of Pinocchio and MuJoCo agree to round-off: both sum the
#: same inertias along the same chain; 1e-9 of the matrix's size leaves
#: room for long chains of products (measured: 2.5e-15).
REL_TOL = 1e-9


def _path(package, folder, name):
    spec = importlib.util.find_spec(package)
    root = os.path.dirname(spec.origin)
    return os.path.join(root, folder, name)


def _load(path, strict=True):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = ftc.load_robot(path, strict=strict)
    for w in caught:
        assert issubclass(w.category, WARNINGS), w
        assert str(w.message).startswith(f"{path}: "), str(w.message)
    return robot


@pytest.mark.parametrize(
    "package, folder, name, expected", FILES, ids=[f[2] for f in FILES]
)
def test_a_packaged_urdf_loads_or_is_refused_naming_the_file(
    package, folder, name, expected
):
    path = _path(package, folder, name)
    if expected == "loads":
        _load(path)
        return
    with pytest.raises(ftc.FiniteTimeCtrlError) as info:
        _load(path)
    message = str(info.value)
    assert message.startswith(f"{path}: {expected}"), message
    assert "\n" not in message


def _mujoco_terms(plant, q):
    """M(q) and g(q) from MuJoCo, in the robot's velocity order."""
    import mujoco

    m, d = plant.model, plant.data
    d.qpos[:] = 0.0
    d.qvel[:] = 0.0
    d.qpos[plant._qadr] = q
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    v = plant._vadr
    return full[np.ix_(v, v)], d.qfrc_bias[v].copy()


@pytest.mark.parametrize(
    "package, folder, name, expected",
    [f for f in FILES if "<inertial>" not in f[3]],
    ids=[f[2] for f in FILES if "<inertial>" not in f[3]],
)
def test_what_loads_has_mujocos_mass_matrix_and_gravity(
    package, folder, name, expected
):
    robot = _load(_path(package, folder, name), strict=False)
    try:
        plant = ftc.plants.MuJoCoPlant(robot)
    except ftc.ModelError as err:
        # MuJoCo takes less than Pinocchio (rods, point masses, mimic
        # joints): the refusal names the file and says why.
        message = str(err)
        assert "\n" not in message
        assert message.startswith(str(robot.urdf_path)) or (
            "MuJoCoPlant maps" in message
        ), message
        return
    rng = np.random.default_rng(0)
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    for q in [robot.neutral(), *rng.uniform(lo, hi, (4, robot.nq))]:
        M_mj, g_mj = _mujoco_terms(plant, q)
        M = robot.mass_matrix(q)
        g = robot.gravity(q)
        scale = max(np.abs(M).max(), 1e-300)
        np.testing.assert_allclose(M, M_mj, rtol=0, atol=REL_TOL * scale)
        g_scale = max(np.abs(g).max(), np.abs(g_mj).max(), 1e-300)
        np.testing.assert_allclose(g, g_mj, rtol=0, atol=REL_TOL * g_scale)
