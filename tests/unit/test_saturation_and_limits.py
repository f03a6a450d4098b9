"""Torque saturation in simulate and reference checks against limits."""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import metrics
from finite_time_ctrl.exceptions import LimitWarning, TrajectoryError
from finite_time_ctrl.trajectories import Quintic, Sinusoid

from ._urdf import arm_urdf, write


@pytest.fixture
def weak_arm(tmp_path):
    """The test arm with a 5 N m effort limit on both joints."""
    return ftc.load_robot(write(tmp_path, arm_urdf(effort="5")))


def _run(robot, **kw):
    traj = Sinusoid(robot, 0.5, 3.0)
    fidc = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    q0 = np.array([0.6, -0.6])
    return ftc.simulate(robot, fidc, traj, q0, t_final=1.0, dt=1e-3, **kw)


def test_saturation_clips_to_the_effort_limit(weak_arm):
    free = _run(weak_arm)
    clipped = _run(weak_arm, saturate=True)
    assert np.abs(free.tau).max() > 5.0  # the test would be vacuous else
    assert np.abs(clipped.tau).max() <= 5.0
    # The mask marks exactly the clipped samples: at |tau| = 5.
    at_limit = np.isclose(np.abs(clipped.tau), 5.0, rtol=0, atol=0)
    np.testing.assert_array_equal(clipped.saturated, at_limit)
    frac = metrics.saturation_fraction(clipped)
    np.testing.assert_allclose(frac, at_limit.mean(axis=0))
    assert frac[0] > 0  # the shoulder lifts both links: it saturates
    joints = metrics.joint_metrics(clipped)
    assert [j["saturation_fraction"] for j in joints] == frac.tolist()


def test_without_saturation_there_is_no_saturation_key(weak_arm):
    rollout = _run(weak_arm)
    assert rollout.saturated is None
    assert metrics.saturation_fraction(rollout) is None
    assert "saturation_fraction" not in metrics.joint_metrics(rollout)[0]


def test_saturation_mask_survives_save_and_load(weak_arm, tmp_path):
    rollout = _run(weak_arm, saturate=True)
    back = ftc.Rollout.load(rollout.save(tmp_path / "r"))
    np.testing.assert_array_equal(back.saturated, rollout.saturated)


def test_zero_effort_limit_means_unlimited():
    # double_pendulum's URDF states effort="0": saturation must not hold
    # its torques at zero.
    robot = ftc.load_robot("double_pendulum")
    traj = Sinusoid(robot, 0.3, 2.0)
    fidc = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    r = ftc.simulate(
        robot, fidc, traj, robot.neutral(), t_final=0.2, dt=1e-3, saturate=True
    )
    assert not r.saturated.any() and np.abs(r.tau).max() > 0


def test_reference_outside_position_limits(paper_arm):
    # paper_2dof's joints are limited to [-pi, pi].
    traj = Quintic(paper_arm, [0.0, 0.0], offset=[3.5, 0.0], duration=1.0)
    first = r"joint 'joint1': q_d=3\.14\d* at t=0\.7\d* s is outside"
    with pytest.raises(TrajectoryError, match=first):
        ftc.check_limits(paper_arm, traj)
    with pytest.warns(LimitWarning, match="position limits"):
        found = ftc.check_limits(paper_arm, traj, on_violation="warn")
    assert len(found) == 1
    ok = Quintic(paper_arm, [0.0, 0.0], offset=[3.0, 0.0], duration=1.0)
    assert ftc.check_limits(paper_arm, ok) == []


def test_reference_above_velocity_limit(paper_arm):
    # Velocity limit 20 rad/s; a sinusoid of amplitude 1 at 25 rad/s.
    traj = Sinusoid(paper_arm, [1.0, 0.1], [25.0, 1.0])
    with pytest.raises(TrajectoryError, match=r"joint 'joint1'.*velocity"):
        ftc.check_limits(paper_arm, traj, t=np.linspace(0, 1, 101))


def test_simulate_checks_limits_when_asked(paper_arm):
    traj = Quintic(paper_arm, [0.0, 0.0], offset=[3.5, 0.0], duration=1.0)
    fidc = ftc.FIDC(paper_arm, Kp=50.0, Kd=25.0, a1=0.5)
    with pytest.raises(TrajectoryError, match="position limits"):
        ftc.simulate(
            paper_arm,
            fidc,
            traj,
            [0.0, 0.0],
            t_final=1.0,
            dt=1e-3,
            check_limits="error",
        )
    with pytest.raises(TrajectoryError, match="on_violation must be one"):
        ftc.check_limits(paper_arm, traj, on_violation="ignore")
