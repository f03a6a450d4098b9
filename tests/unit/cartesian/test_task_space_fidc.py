"""TaskSpaceFIDC as a law of the loop: contract, errors, singularities."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cartesian import (
    Circle,
    frame_errors,
    joint_reference,
    poses,
)
from finite_time_ctrl.controllers import TaskSpaceFIDC
from finite_time_ctrl.exceptions import (
    GainError,
    ModelError,
    SettingError,
    SingularityError,
)
from finite_time_ctrl.trajectories import Quintic

from .conftest import POSTURES


def _law(robot, **kw):
    kw = {"frame": "tool0", "Kp": 50.0, "Kd": 25.0, "a1": 0.5, **kw}
    return TaskSpaceFIDC(robot, **kw)


def test_repr_gains_and_immutability(ur5):
    law = _law(ur5, axes="x,y,z")
    text = repr(law)
    assert "frame='tool0'" in text and "axes=('x', 'y', 'z')" in text
    assert "Kp=[50., 50., 50.]" in text and "Kp_null=" in text
    with pytest.raises(AttributeError, match="immutable"):
        law.Kp = 1.0
    assert law.describe()["parameters"]["frame"] == "tool0"


def test_batch_is_each_member_and_pickles(ur5, rng):
    law = _law(ur5)
    q_d = np.tile(POSTURES["ur5"], (4, 1)) + rng.uniform(-0.1, 0.1, (4, 6))
    q = q_d + rng.uniform(-0.05, 0.05, (4, 6))
    v, v_d, a_d = rng.uniform(-0.5, 0.5, (3, 4, 6))
    batch = law.batch_torques(q, v, q_d, v_d, a_d)
    again = pickle.loads(pickle.dumps(law))
    for i in range(4):
        one = again.torque(q[i], v[i], q_d[i], v_d[i], a_d[i])
        np.testing.assert_allclose(batch[i], one, rtol=1e-12, atol=1e-10)


def test_at_the_reference_the_torque_is_the_inverse_dynamics(ur5, rng):
    """Zero error: tau = M a_d + h, the joint reference's own torque.

    The task error is computed from two forward kinematics and is zero to
    round-off, eps ~ 1e-15 m or rad; Sig(.)^a1 is not Lipschitz at zero
    (the style guide's note on finite-time laws), so that round-off
    reaches the acceleration as Kp eps^a1 + Kd eps^a2, and the torque as
    |M| times it."""
    law = _law(ur5)
    q = POSTURES["ur5"]
    v, a = rng.uniform(-0.5, 0.5, (2, 6))
    want = ur5.inverse_dynamics(q, v, a)
    eps = 1e-15
    slack = 50.0 * eps**law.a1 + 25.0 * eps**law.a2
    tol = np.linalg.norm(ur5.mass_matrix(q), 2) * slack
    got = law.torque(q, v, q, v, a)
    np.testing.assert_allclose(got, want, rtol=0, atol=tol)


def test_bad_settings_name_the_culprit(ur5, paper_arm):
    with pytest.raises(GainError, match=r"the task has 6"):
        _law(ur5, Kp=[1.0, 2.0])
    with pytest.raises(GainError, match="open interval"):
        _law(ur5, a1=1.5)
    with pytest.raises(SettingError, match="task has 6 axes"):
        TaskSpaceFIDC(paper_arm, frame="tool", Kp=1, Kd=1, a1=0.5)
    with pytest.raises(SettingError, match="axes must be distinct"):
        _law(ur5, axes=("x", "x"))
    with pytest.raises(ModelError, match="no frame 'tcp'"):
        _law(ur5, frame="tcp")
    with pytest.raises(SettingError, match="min_manipulability"):
        _law(ur5, min_manipulability=-1)


def test_the_circle_is_tracked_to_the_sampling_floor(ur5):
    """Started on the reference: the TCP stays within 1e-6 m and 1e-5 rad
    of the circle (the figures of docs/cartesian.md are ~1e-9)."""
    p, R = poses(ur5, "tool0", POSTURES["ur5"][None])
    path = Circle.starting_at(p[0], R[0], 0.05, 0.5, normal=(1, 0, 0))
    ik = joint_reference(ur5, "tool0", path, POSTURES["ur5"], t_final=0.3)
    ref = ik.trajectory(0.0)
    ro = ftc.simulate(
        ur5, _law(ur5), ik.trajectory, ref.q, ref.v, t_final=0.3, dt=1e-3
    )
    err = frame_errors(ro, ur5, "tool0", path)
    assert err.position_norm.max() <= 1e-6
    assert err.orientation_norm.max() <= 1e-5


def test_a_reference_into_the_singularity_is_refused_naming_the_joint(ur5):
    q0 = POSTURES["ur5"]
    straight = q0.copy()
    straight[2] = 0.0  # the elbow: the arm stretched
    traj = Quintic(ur5, q0, offset=straight - q0, duration=1.0)
    with pytest.raises(SingularityError, match="elbow_joint") as info:
        ftc.simulate(ur5, _law(ur5), traj, q0, t_final=1.0, dt=1e-3)
    report = info.value.report
    assert report.manipulability < report.threshold
    assert 0 < report.t < 1.0
