"""Trajectories: Eq. (16) and the hold-the-end-point contract."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finite_time_ctrl.trajectories import PaperTrajectory, Trajectory


def _eq16(t):
    """Eq. (16) with Python's math, one time at a time."""
    f = 1.0 - math.exp(-0.05 * t**3)
    return np.array([1.57 * math.sin(2 * t) * f, 1.2 * math.sin(3 * t) * f])


def test_paper_trajectory_values():
    traj = PaperTrajectory()
    for t in (0.0, 0.3, 1.0, 2.7, 5.0, 11.0):
        np.testing.assert_allclose(traj(t).q, _eq16(t), rtol=0, atol=1e-15)


def test_paper_trajectory_starts_at_rest():
    ref = PaperTrajectory()(0.0)
    for x in ref:
        np.testing.assert_array_equal(x, 0.0)


def test_paper_trajectory_derivatives_are_consistent():
    """Analytic v and a against central differences of q and v."""
    traj = PaperTrajectory()
    h = 1e-5
    for t in np.linspace(0.05, 8.0, 40):
        ref = traj(t)
        plus, minus = traj(t + h), traj(t - h)
        # Central difference error: h^2/6 |q'''| <= 1e-10 * 6 (|q'''| is at
        # most ~ 1.57 * 8 + ... < 60), round-off eps |q| / h ~ 2e-11.
        np.testing.assert_allclose(
            (plus.q - minus.q) / (2 * h), ref.v, rtol=0, atol=1e-8
        )
        np.testing.assert_allclose(
            (plus.v - minus.v) / (2 * h), ref.a, rtol=0, atol=1e-7
        )


def test_sample_matches_call():
    traj = PaperTrajectory()
    t = np.linspace(0, 5, 11)
    q, v, a = traj.sample(t)
    assert q.shape == v.shape == a.shape == (11, 2)
    for k, tk in enumerate(t):
        np.testing.assert_array_equal(traj(tk).q, q[k])
        np.testing.assert_array_equal(traj(tk).a, a[k])


class _Ramp(Trajectory):
    nq = nv = 1
    t_start, t_end = 1.0, 2.0

    def evaluate(self, t):
        n = t.shape[0]
        return t[:, None] ** 2, 2 * t[:, None], np.full((n, 1), 2.0)


@pytest.mark.parametrize("t, q", [(0.0, 1.0), (0.5, 1.0), (3.0, 4.0)])
def test_outside_the_interval_the_end_point_is_held(t, q):
    ref = _Ramp()(t)
    assert ref.q[0] == q and ref.v[0] == 0.0 and ref.a[0] == 0.0


def test_inside_the_interval_is_untouched():
    ref = _Ramp()(1.5)
    assert (ref.q[0], ref.v[0], ref.a[0]) == (2.25, 3.0, 2.0)


def test_the_paper_trajectory_about_a_center_is_shifted_only():
    """center moves q_d by q_c and leaves v_d, a_d as in Eq. (16)."""
    from finite_time_ctrl.trajectories import PaperTrajectory

    t = np.linspace(0.0, 3.0, 31)
    plain = PaperTrajectory().sample(t)
    moved = PaperTrajectory(center=[0.5, -0.25]).sample(t)
    np.testing.assert_allclose(
        moved.q - plain.q, [[0.5, -0.25]] * 31, atol=1e-15
    )
    np.testing.assert_array_equal(moved.v, plain.v)
    np.testing.assert_array_equal(moved.a, plain.a)
    assert "center=[0.5, -0.25]" in repr(PaperTrajectory(center=[0.5, -0.25]))


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"center": [0.1, 0.2, 0.3]}, "center"),
        ({"frequency": [1.0]}, "frequency"),
    ],
)
def test_the_paper_trajectory_names_a_parameter_of_the_wrong_size(
    kwargs, name
):
    from finite_time_ctrl.exceptions import ShapeError

    with pytest.raises(ShapeError, match=f"{name} has shape"):
        PaperTrajectory(**kwargs)
