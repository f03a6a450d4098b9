"""Robot: Pinocchio's terms of Eq. (1) against Eq. (15) and each other."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl._resources import bundled_robots
from tests import closed_form as cf

# Eq. (15) entries are O(10) and Pinocchio's recursions add a few tens of
# round-offs of 2.2e-16 each (about 1e-14): 1e-12 leaves a margin of 100.
TOL_EQ15 = 1e-12


def _random_state(rng):
    return rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5.0, 5.0, 2)


def test_mass_matrix_equals_eq15(paper_arm, rng):
    for _ in range(50):
        q, _ = _random_state(rng)
        np.testing.assert_allclose(
            paper_arm.mass_matrix(q), cf.mass_matrix(q), rtol=0, atol=TOL_EQ15
        )


def test_coriolis_matrix_itself_equals_eq15(paper_arm, rng):
    for _ in range(50):
        q, v = _random_state(rng)
        np.testing.assert_allclose(
            paper_arm.coriolis_matrix(q, v),
            cf.coriolis_matrix(q, v),
            rtol=0,
            atol=TOL_EQ15,
        )


def test_gravity_equals_eq15(paper_arm, rng):
    for _ in range(50):
        q, _ = _random_state(rng)
        np.testing.assert_allclose(
            paper_arm.gravity(q), cf.gravity(q), rtol=0, atol=TOL_EQ15
        )


def test_hangs_down_at_zero(paper_arm):
    np.testing.assert_array_equal(paper_arm.gravity(np.zeros(2)), 0.0)


def test_mdot_minus_2c_is_skew_on_paper_arm(paper_arm, rng):
    for _ in range(50):
        q, v = _random_state(rng)
        N = cf.mass_matrix_dot(q, v) - 2 * paper_arm.coriolis_matrix(q, v)
        np.testing.assert_allclose(N, -N.T, rtol=0, atol=TOL_EQ15)


def test_mdot_minus_2c_is_skew_on_a_6dof_tree(rng):
    robot = ftc.load_robot(pin.buildSampleModelManipulator())
    h = 1e-6
    for _ in range(10):
        q = pin.randomConfiguration(robot.model)
        v = rng.uniform(-2, 2, robot.nv)
        # Central difference of M along v: truncation h^2 |M'''| ~ 1e-12,
        # round-off eps |M| / h ~ 2e-16 * 10 / 1e-6 = 2e-9: allow 1e-7.
        Mdot = (
            robot.mass_matrix(robot.integrate(q, h * v))
            - robot.mass_matrix(robot.integrate(q, -h * v))
        ) / (2 * h)
        N = Mdot - 2 * robot.coriolis_matrix(q, v)
        np.testing.assert_allclose(N, -N.T, rtol=0, atol=1e-7)
        assert np.abs(N).max() > 1e-3  # the check is not vacuous


def test_mass_matrix_columns_are_rnea_differences(rng):
    robot = ftc.load_robot(pin.buildSampleModelManipulator())
    q = pin.randomConfiguration(robot.model)
    zero = np.zeros(robot.nv)
    g = robot.inverse_dynamics(q, zero, zero)
    M = robot.mass_matrix(q)
    for i in range(robot.nv):
        col = robot.inverse_dynamics(q, zero, np.eye(robot.nv)[i]) - g
        np.testing.assert_allclose(M[:, i], col, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(M, M.T)


def test_inverse_and_forward_dynamics_match_eq15(paper_arm, rng):
    """The mimic rotor makes aba refuse: the Cholesky path is used."""
    assert paper_arm.has_mimic
    with pytest.raises(RuntimeError, match="[Mm]imic"):
        pin.aba(
            paper_arm.model,
            paper_arm.data,
            np.zeros(2),
            np.zeros(2),
            np.zeros(2),
        )
    for _ in range(20):
        q, v = _random_state(rng)
        a = rng.normal(size=2)
        tau = cf.mass_matrix(q) @ a + cf.coriolis_matrix(q, v) @ v
        tau += cf.gravity(q)
        np.testing.assert_allclose(
            paper_arm.inverse_dynamics(q, v, a), tau, rtol=0, atol=1e-11
        )
        # Solving with M (condition number ~ 40) loses ~ 2 digits more.
        np.testing.assert_allclose(
            paper_arm.forward_dynamics(q, v, tau), a, rtol=0, atol=1e-11
        )


DAMPED = """<?xml version="1.0"?>
<robot name="damped">
  <link name="base"/>
  <link name="l1">
    <inertial><mass value="2"/><origin xyz="0 0 -0.3"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="l2">
    <inertial><mass value="1"/><origin xyz="0 0 -0.2"/>
      <inertia ixx="0.05" iyy="0.05" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><dynamics damping="0.7"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <joint name="b" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 -0.6"/><axis xyz="0 1 0"/><dynamics damping="0.2"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
</robot>
"""


@pytest.fixture
def damped_robot(tmp_path):
    path = tmp_path / "damped.urdf"
    path.write_text(DAMPED)
    return ftc.load_robot(path)


def test_damping_is_read_from_urdf_and_applied(damped_robot, rng):
    np.testing.assert_array_equal(damped_robot.damping, [0.7, 0.2])
    m, d = damped_robot.model, damped_robot.data
    for _ in range(10):
        q, v = _random_state(rng)
        a = rng.normal(size=2)
        bare = pin.rnea(m, d, q, v, a)
        np.testing.assert_allclose(
            damped_robot.inverse_dynamics(q, v, a),
            bare + [0.7 * v[0], 0.2 * v[1]],
            rtol=0,
            atol=1e-12,
        )
        tau = damped_robot.inverse_dynamics(q, v, a)
        np.testing.assert_allclose(
            damped_robot.forward_dynamics(q, v, tau), a, rtol=0, atol=1e-10
        )


def test_shape_errors_name_the_argument(paper_arm):
    with pytest.raises(ftc.ShapeError, match=r"q has shape \(3,\).*nq=2"):
        paper_arm.mass_matrix(np.zeros(3))
    with pytest.raises(ftc.ShapeError, match=r"tau has shape \(1,\).*nv=2"):
        paper_arm.forward_dynamics(np.zeros(2), np.zeros(2), np.zeros(1))


def test_repr(paper_arm):
    assert repr(paper_arm) == "Robot(name='paper_2dof', nq=2, nv=2)"


def _parse_inertials(path):
    root = ET.parse(path).getroot()
    for link in root.iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass = float(inertial.find("mass").get("value"))
        i = inertial.find("inertia")
        inertia = np.array(
            [
                [float(i.get(k)) for k in ("ixx", "ixy", "ixz")],
                [float(i.get(k)) for k in ("ixy", "iyy", "iyz")],
                [float(i.get(k)) for k in ("ixz", "iyz", "izz")],
            ]
        )
        yield link.get("name"), mass, inertia


def test_bundled_arm_is_physical():
    """Positive masses, positive-definite inertias, triangle inequality."""
    links = list(_parse_inertials(bundled_robots()["paper_2dof"]))
    assert {name for name, _, _ in links} == {"link1", "link2", "rotor"}
    for name, mass, inertia in links:
        assert mass > 0, name
        eig = np.linalg.eigvalsh(inertia)
        assert eig.min() > 0, name
        # Principal moments: each at most the sum of the other two.
        assert eig.sum() - 2 * eig.max() >= 0, name


def test_bundled_arm_has_visual_geometry(paper_arm):
    geom = pin.buildGeomFromUrdf(
        paper_arm.model, str(paper_arm.urdf_path), pin.GeometryType.VISUAL
    )
    names = {geom.geometryObjects[i].name for i in range(geom.ngeoms)}
    assert len(names) >= 4  # base, two links, the rotor (and its mark)
