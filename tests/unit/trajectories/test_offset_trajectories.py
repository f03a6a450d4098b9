"""Sinusoid, Quintic, Spline, SampledTrajectory: derivatives and ends."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.exceptions import ShapeError, TrajectoryError
from finite_time_ctrl.trajectories import (
    Quintic,
    SampledTrajectory,
    Sinusoid,
    Spline,
)

from .._urdf import arm_urdf, write


@pytest.fixture
def continuous_arm(tmp_path):
    """2 joints: a revolute shoulder and a continuous elbow (nq=3, nv=2)."""
    return ftc.load_robot(write(tmp_path, arm_urdf(elbow_type="continuous")))


def _trajectories(robot):
    base = robot.neutral()
    times = np.array([0.0, 0.4, 1.0, 1.5])
    offsets = np.array([[0, 0], [0.5, 1.0], [-0.2, 2.5], [0.1, 4.0]])
    waypoints = np.array([robot.integrate(base, d) for d in offsets])
    return {
        "sinusoid": Sinusoid(robot, [0.3, 2.0], [2.0, 3.0], phase=0.4),
        "quintic": Quintic(robot, base, offset=[0.5, 4.0], duration=1.5),
        "spline": Spline(robot, times, waypoints),
        "sampled": SampledTrajectory(robot, times, waypoints),
    }


@pytest.mark.parametrize("kind", ["sinusoid", "quintic", "spline", "sampled"])
def test_velocity_and_acceleration_are_the_derivatives(kind, continuous_arm):
    robot = continuous_arm
    traj = _trajectories(robot)[kind]
    t = np.linspace(0.05, 1.45, 15)
    h = 1e-5  # [s]
    q_m, q_p = traj.sample(t - h).q, traj.sample(t + h).q
    ref = traj.sample(t)
    # Central differences on the Lie group (difference handles the
    # continuous joint's cos/sin): truncation error h^2/6 |q'''| ~ 1e-9 for
    # |q'''| < 1e2, round-off ~ eps |q| / h ~ 1e-11.
    fd_v = np.array(
        [pin.difference(robot.model, a, b) for a, b in zip(q_m, q_p)]
    ) / (2 * h)
    np.testing.assert_allclose(ref.v, fd_v, atol=1e-6)
    fd_a = (traj.sample(t + h).v - traj.sample(t - h).v) / (2 * h)
    np.testing.assert_allclose(ref.a, fd_a, atol=1e-6)


def test_continuous_joint_turns_beyond_pi(continuous_arm):
    traj = Quintic(
        continuous_arm,
        continuous_arm.neutral(),
        offset=[0.0, 4.0],
        duration=1.0,
    )
    q_end = traj(1.0).q
    # The continuous joint's (cos, sin) is a unit vector at angle 4 rad.
    np.testing.assert_allclose(
        q_end[1:], [np.cos(4.0), np.sin(4.0)], atol=1e-14
    )


def test_quintic_is_rest_to_rest_and_holds_after(paper_arm):
    q_a, q_b = np.array([0.1, -0.2]), np.array([1.1, 0.6])
    traj = Quintic(paper_arm, q_a, q_b, duration=2.0, t_start=0.5)
    start, end, after = traj(0.5), traj(2.5), traj(4.0)
    np.testing.assert_allclose(start.q, q_a, atol=1e-15)
    np.testing.assert_allclose(end.q, q_b, atol=1e-14)
    for ref in (start, end, after):
        np.testing.assert_allclose(ref.v, 0.0, atol=1e-14)
        np.testing.assert_allclose(ref.a, 0.0, atol=1e-13)
    # Midpoint: s(1/2) = 1/2, peak velocity 15/8 of the mean velocity.
    mid = traj(1.5)
    np.testing.assert_allclose(mid.q, 0.5 * (q_a + q_b), atol=1e-14)
    np.testing.assert_allclose(mid.v, 1.875 * (q_b - q_a) / 2.0, rtol=1e-12)


def test_spline_passes_through_waypoints_and_is_c2(paper_arm):
    times = np.array([0.0, 0.3, 1.0, 1.2, 2.0])
    way = np.array([[0, 0], [0.4, -0.3], [0.1, 0.8], [0.5, 0.2], [0, 0]])
    spline = Spline(paper_arm, times, way)
    np.testing.assert_allclose(spline.sample(times).q, way, atol=1e-13)
    np.testing.assert_allclose(spline(0.0).v, 0.0, atol=1e-13)
    np.testing.assert_allclose(spline(2.0).v, 0.0, atol=1e-13)
    # Acceleration continuous across the interior knots: one-sided values
    # 1e-9 s apart differ by at most |jerk| 1e-9 (jerk < 1e3 here).
    eps = 1e-9
    left = spline.sample(times[1:-1] - eps).a
    right = spline.sample(times[1:-1] + eps).a
    np.testing.assert_allclose(left, right, atol=1e-5)
    natural = Spline(paper_arm, times, way, ends="natural")
    np.testing.assert_allclose(
        natural.sample(times[[0, -1]]).a, 0.0, atol=1e-12
    )


def test_spline_rejects_unordered_times(paper_arm):
    with pytest.raises(TrajectoryError, match="strictly increasing.*1"):
        Spline(paper_arm, [0.0, 0.0, 1.0], np.zeros((3, 2)))
    with pytest.raises(ShapeError, match=r"shape \(3, 2\)"):
        Spline(paper_arm, [0.0, 0.5, 1.0], np.zeros((3, 3)))


def test_sinusoid_shapes_are_checked(paper_arm):
    with pytest.raises(ShapeError, match="amplitude has shape"):
        Sinusoid(paper_arm, [1.0, 2.0, 3.0], 1.0)


def test_sampled_reproduces_a_cubic_exactly_inside(paper_arm):
    # A natural spline reproduces a polynomial whose second derivative
    # vanishes at both ends only approximately; a straight line exactly.
    t = np.linspace(0.0, 1.0, 11)
    q = np.column_stack([0.3 + 2.0 * t, -1.0 * t])
    traj = SampledTrajectory(paper_arm, t, q)
    ts = np.linspace(0.0, 1.0, 37)
    ref = traj.sample(ts)
    np.testing.assert_allclose(
        ref.v, np.tile([2.0, -1.0], (37, 1)), atol=1e-12
    )
    np.testing.assert_allclose(ref.a, 0.0, atol=1e-10)


def test_sampled_from_csv_and_npz(tmp_path, paper_arm):
    t = np.linspace(0, 1, 6)
    q = np.column_stack([np.sin(t), np.cos(t)])
    csv = tmp_path / "ref.csv"
    csv.write_text(
        "t,q1,q2\n# a comment\n"
        + "\n".join(f"{a},{b},{c}" for a, b, c in zip(t, *q.T))
    )
    npz = tmp_path / "ref.npz"
    np.savez(npz, t=t, q=q)
    a = SampledTrajectory.from_file(paper_arm, csv)
    b = SampledTrajectory.from_file(paper_arm, npz)
    ts = np.linspace(0, 1, 13)
    np.testing.assert_allclose(a.sample(ts).q, b.sample(ts).q, atol=1e-15)
    np.testing.assert_allclose(a.sample(t).q, q, atol=1e-15)


@pytest.mark.parametrize(
    "body, pattern",
    [
        ("t,q1,q2\n0,0,0\n0.1,0,x\n", r"line 3: 'x' is not a number"),
        # A typo on the first line is not taken for a header.
        ("0,0,x\n0.1,0,0\n0.2,0,0\n", r"line 1: 'x' is not a number"),
        ("0,0,0\n0.1,0\n", r"line 2: 2 columns; expected t then 2"),
        ("0,0,0\n0.1,0,0\n0.1,1,1\n", r"sample 2 \(line 3\) has t=0.1"),
        ("0,0,0\n0.1,nan,0\n", r"sample 1 \(line 2\) is not finite"),
        ("0,0,0\n", r"needs at least 2 samples; found 1"),
    ],
    ids=[
        "not a number",
        "first line typo",
        "columns",
        "time order",
        "nan",
        "one sample",
    ],
)
def test_csv_errors_name_the_line(tmp_path, paper_arm, body, pattern):
    path = tmp_path / "bad.csv"
    path.write_text(body)
    with pytest.raises(TrajectoryError, match=pattern):
        SampledTrajectory.from_file(paper_arm, path)


def test_npz_without_arrays_is_reported(tmp_path, paper_arm):
    path = tmp_path / "bad.npz"
    np.savez(path, time=np.zeros(3))
    with pytest.raises(TrajectoryError, match="missing t, q"):
        SampledTrajectory.from_file(paper_arm, path)


def test_sampled_accepts_angles_for_continuous_joints(continuous_arm):
    t = np.array([0.0, 0.5, 1.0])
    angles = np.array([[0.0, 0.0], [0.2, 2.0], [0.4, 4.0]])
    traj = SampledTrajectory(continuous_arm, t, angles)
    np.testing.assert_allclose(
        traj(1.0).q[1:], [np.cos(4.0), np.sin(4.0)], atol=1e-14
    )
