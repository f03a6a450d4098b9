"""load_robot: models, wrappers, locked joints, friction, continuous joints."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.exceptions import ModelError, ShapeError

from ._urdf import arm_urdf, write


def test_pin_model_and_robot_wrapper_load(paper_arm):
    model = pin.buildSampleModelManipulator()
    robot = ftc.load_robot(model)
    assert (robot.nq, robot.nv) == (model.nq, model.nv)
    wrapper = pin.RobotWrapper(paper_arm.model)
    assert ftc.load_robot(wrapper).nv == 2


def test_panda_with_fingers_locked_is_the_reduced_arm():
    full = ftc.load_robot("panda")
    arm = ftc.load_robot("panda", locked_joints=["panda_finger_joint1"])
    # Locking the primary finger locks its mimic joint as well.
    assert (full.nv, arm.nv, arm.nq) == (8, 7, 7)
    assert "panda_finger_joint2" not in arm.model.names
    # The fingers' mass stays on the hand: gravity torques of the arm
    # joints match the full model's at the locked finger value.
    q = np.array([0.1, -0.5, 0.2, -2.0, 0.3, 1.5, 0.4])
    np.testing.assert_allclose(
        arm.gravity(q),
        full.gravity(np.r_[q, 0.0])[:7],
        rtol=1e-12,
        atol=1e-12,
    )


def test_locking_a_mimic_follower_alone_is_refused():
    with pytest.raises(ModelError, match="lock 'panda_finger_joint1'"):
        ftc.load_robot("panda", locked_joints=["panda_finger_joint2"])


def test_locking_an_unknown_joint_suggests_names():
    with pytest.raises(ModelError, match="did you mean panda_joint1"):
        ftc.load_robot("panda", locked_joints=["panda_joint_1"])


def test_q_locked_shape_is_checked():
    with pytest.raises(ShapeError, match=r"full model has nq=8"):
        ftc.load_robot(
            "panda", locked_joints=["panda_finger_joint1"], q_locked=[0, 0]
        )


def test_viscous_friction_adds_to_urdf_damping(tmp_path, rng):
    path = write(tmp_path, arm_urdf(damping="0.2"))
    plain = ftc.load_robot(path)
    rough = ftc.load_robot(path, viscous_friction=[0.5, 1.5])
    np.testing.assert_array_equal(plain.damping, [0.2, 0.0])
    np.testing.assert_array_equal(rough.damping, [0.7, 1.5])
    q, v, a = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
    np.testing.assert_allclose(
        rough.inverse_dynamics(q, v, a) - plain.inverse_dynamics(q, v, a),
        [0.5 * v[0], 1.5 * v[1]],
        rtol=1e-12,
    )
    with pytest.raises(ModelError, match=r"viscous_friction\[1\]=-1"):
        ftc.load_robot(path, viscous_friction=[0.0, -1.0])


def test_continuous_joint_urdf_has_nq_above_nv(tmp_path):
    robot = ftc.load_robot(write(tmp_path, arm_urdf(elbow_type="continuous")))
    assert (robot.nq, robot.nv) == (3, 2)
    assert not robot.is_euclidean


def test_damping_rate_is_the_largest_eigenvalue_of_minv_d(tmp_path):
    robot = ftc.load_robot(write(tmp_path, arm_urdf(damping="0.3")))
    q = np.array([0.2, 0.7])
    lam = np.linalg.eigvals(
        np.linalg.solve(robot.mass_matrix(q), np.diag(robot.damping))
    )
    assert robot.damping_rate(q) == pytest.approx(lam.real.max(), rel=1e-10)
