"""Pose paths: the circle, timed poses from files, a held pose."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from finite_time_ctrl.cartesian import Circle, PosePath, PoseSamples
from finite_time_ctrl.exceptions import ShapeError, TrajectoryError


def test_circle_has_its_radius_period_and_start(rng):
    R0 = pin.exp3(rng.normal(size=3))
    start = np.array([0.4, 0.1, 0.3])
    c = Circle.starting_at(start, R0, 0.05, 0.5, normal=(1, 0, 0))
    t = np.linspace(0, 2, 41)
    p, R = c.sample(t)
    np.testing.assert_allclose(p[0], start, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(p - c.center, axis=1), 0.05)
    np.testing.assert_allclose(p[-1], p[0], atol=1e-15)  # 2 s = one turn
    np.testing.assert_allclose((p - c.center) @ [1, 0, 0], 0, atol=1e-15)
    np.testing.assert_array_equal(R, np.broadcast_to(R0, R.shape))


def test_circle_refuses_bad_numbers():
    with pytest.raises(TrajectoryError, match="radius must be a finite"):
        Circle(np.zeros(3), -0.1, 0.5)
    with pytest.raises(TrajectoryError, match="must be a rotation"):
        Circle(np.zeros(3), 0.1, 0.5, rotation=2 * np.eye(3))


def test_pose_samples_pass_through_their_samples(rng):
    t = np.array([0.0, 0.4, 1.0, 1.5])
    p = rng.uniform(-0.5, 0.5, (4, 3))
    R = np.array([pin.exp3(0.4 * rng.normal(size=3)) for _ in t])
    path = PoseSamples(t, p, R)
    got_p, got_R = path.sample(t)
    np.testing.assert_allclose(got_p, p, atol=1e-14)
    np.testing.assert_allclose(got_R, R, atol=1e-13)
    # Held after the end, as a joint trajectory.
    np.testing.assert_allclose(path(9.0).position, p[-1], atol=1e-14)


def test_pose_csv_round_trip(tmp_path, rng):
    t = np.linspace(0, 1, 5)
    p = rng.uniform(-0.5, 0.5, (5, 3))
    R = np.array([pin.exp3(0.3 * rng.normal(size=3)) for _ in t])
    path = PoseSamples(t, p, R)
    back = PoseSamples.from_file(path.to_file(tmp_path / "path.csv"))
    np.testing.assert_allclose(back.sample(t).rotation, R, atol=1e-12)
    np.testing.assert_allclose(back.sample(t).position, p, atol=1e-15)


def test_pose_npz_and_its_errors(tmp_path):
    q = np.tile([0.1, 0.2, 0.3, 0, 0, 0, 1.0], (3, 1))
    np.savez(tmp_path / "ok.npz", t=[0.0, 1.0, 2.0], pose=q)
    path = PoseSamples.from_file(tmp_path / "ok.npz")
    np.testing.assert_allclose(path(0.5).position, [0.1, 0.2, 0.3])
    np.savez(tmp_path / "bad.npz", t=[0.0, 1.0], q=q[:2])
    with pytest.raises(TrajectoryError, match="needs arrays t"):
        PoseSamples.from_file(tmp_path / "bad.npz")
    (tmp_path / "short.csv").write_text("t,x,y,z\n0,1,2,3\n1,1,2,3\n")
    with pytest.raises(TrajectoryError, match="line 2: 4 columns"):
        PoseSamples.from_file(tmp_path / "short.csv")
    (tmp_path / "norm.csv").write_text("0,0,0,0,0,0,0,2\n1,0,0,0,0,0,0,1\n")
    with pytest.raises(TrajectoryError, match="unit quaternion"):
        PoseSamples.from_file(tmp_path / "norm.csv")


def test_pose_samples_shapes_are_checked():
    with pytest.raises(ShapeError, match=r"expected \(2, 3\)"):
        PoseSamples([0, 1], np.zeros((2, 2)), np.tile(np.eye(3), (2, 1, 1)))
    with pytest.raises(TrajectoryError, match="strictly increasing"):
        PoseSamples([1, 0], np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1)))


def test_a_held_pose_is_a_path():
    target = PosePath.hold([0.3, 0.0, 0.5])
    np.testing.assert_allclose(target(5.0).position, [0.3, 0.0, 0.5])
    np.testing.assert_allclose(target(0.0).rotation, np.eye(3))
