"""The differential IK: exact poses at the knots, within the limits."""

from __future__ import annotations

import numpy as np
import pytest

from finite_time_ctrl.cartesian import (
    Circle,
    PoseSamples,
    frame_errors,
    joint_reference,
    poses,
)
from finite_time_ctrl.cartesian.ik import TOLERANCE
from finite_time_ctrl.exceptions import IKError, ModelError, SingularityError

from .conftest import FRAMES, POSTURES


def _circle(robot, name, t_end=np.inf):
    p, R = poses(robot, FRAMES[name], POSTURES[name][None])
    return Circle.starting_at(
        p[0], R[0], 0.05, 0.5, normal=(1, 0, 0), t_end=t_end
    )


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_knots_are_on_the_path_within_the_limits(name, request):
    robot = request.getfixturevalue(name)
    path = _circle(robot, name)
    ik = joint_reference(
        robot, FRAMES[name], path, POSTURES[name], t_final=0.4
    )
    assert ik.position_error.max() <= TOLERANCE
    assert ik.orientation_error.max() <= TOLERANCE
    h = np.diff(ik.times)
    dq = np.abs(np.diff(ik.q, axis=0))
    assert np.all(dq <= robot.velocity_limit * h[:, None] + 1e-12)
    assert np.all(ik.q >= robot.lower_position_limit)
    assert np.all(ik.q <= robot.upper_position_limit)


def test_between_knots_the_spline_stays_on_the_path(ur5):
    """The spline's interpolation error is at most 5/384 h^4 |q''''| per
    joint (de Boor); |q''''| h^4 is the knots' fourth difference, so the
    bound is measured, not assumed; the frame moves by at most |J| times
    that."""
    path = _circle(ur5, "ur5")
    ik = joint_reference(ur5, "tool0", path, POSTURES["ur5"], t_final=0.6)
    fourth = np.abs(np.diff(ik.q, n=4, axis=0)).max(axis=0)
    bound_q = 5 / 384 * fourth
    lever = 1.5  # [m]: farther than the UR5 reaches from any joint axis
    bound = lever * bound_q.sum() + TOLERANCE
    t = np.linspace(0.1, 0.5, 397)  # between knots, not at them
    ref = ik.trajectory.sample(t)

    class R:  # what frame_errors reads of a rollout
        pass

    r = R()
    r.t, r.q, r.q_d = t, ref.q, ref.q
    err = frame_errors(r, ur5, "tool0", path)
    assert err.position_norm.max() <= bound
    assert err.position_norm.max() < 1e-8  # and it is small


def test_the_posture_task_keeps_a_redundant_arm_near_its_posture(panda):
    path = _circle(panda, "panda")
    kw = dict(t_final=1.0, dt=0.01)
    held = joint_reference(
        panda, FRAMES["panda"], path, POSTURES["panda"], **kw
    )
    free = joint_reference(
        panda, FRAMES["panda"], path, POSTURES["panda"], posture_cost=0.0, **kw
    )
    drift = np.abs(held.q - held.q[0]).max()
    assert drift < np.abs(free.q - free.q[0]).max()
    assert held.position_error.max() <= TOLERANCE


def test_a_path_into_the_stretched_arm_names_the_elbow(ur5):
    q0 = POSTURES["ur5"]
    p, R = poses(ur5, "tool0", q0[None])
    out = p[0] * [1, 1, 0] / np.linalg.norm(p[0, :2])
    path = PoseSamples([0, 20], [p[0], p[0] + 0.6 * out], [R[0], R[0]])
    with pytest.raises(IKError, match="elbow_joint.*manipulability has fal"):
        joint_reference(ur5, "tool0", path, q0, dt=0.05)


def test_below_the_threshold_is_a_singularity_report(ur5):
    path = _circle(ur5, "ur5")
    with pytest.raises(SingularityError, match="manipulability") as info:
        joint_reference(
            ur5,
            "tool0",
            path,
            POSTURES["ur5"],
            t_final=0.1,
            min_manipulability=0.5,
        )
    report = info.value.report
    assert report.t == 0.0 and report.manipulability < 0.5
    assert report.joint in ur5.velocity_names


def test_unreachable_start_and_unknown_frame(ur5):
    far = PoseSamples([0, 1], [[5.0, 0, 0]] * 2, [np.eye(3)] * 2)
    with pytest.raises(IKError, match="out of reach"):
        joint_reference(ur5, "tool0", far, POSTURES["ur5"])
    with pytest.raises(ModelError, match="did you mean tool0"):
        joint_reference(ur5, "tool", far, POSTURES["ur5"])
