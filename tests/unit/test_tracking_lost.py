"""A rollout that ends far from its reference is not a success.

An all-point-mass arm under ``--lenient`` ended at 21.8 rad and a hand
with Coulomb friction on ``--plant mujoco`` at 50.6 rad, each reported as
"reached t_final", exit 0: only NaN and 10^6 counted as divergence. The
rule (``finite_time_ctrl.tracking``): |e_j| above
``GROWTH (|e_j(0)| + R_j) + FLOOR`` over a tenth of the run.
"""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.cli import track as track_cli
from finite_time_ctrl.rollout import LOST, STATUS_MESSAGES
from finite_time_ctrl.tracking import (
    FLOOR,
    GROWTH,
    WINDOW,
    lost_tracking,
    may_be_lost,
    tracking_bounds,
)
from tests.unit._urdf import arm_urdf, write

NAMES = ["a", "b"]


def _times(n=1001, t_final=1.0):
    return np.linspace(0.0, t_final, n)


def test_the_bound_is_growth_times_start_and_range_plus_floor():
    e = np.array([[0.1, -0.2], [0.0, 0.0], [0.0, 0.0]])
    offset = np.array([[0.0, 0.0], [0.3, -0.1], [-0.2, 0.4]])
    np.testing.assert_allclose(
        tracking_bounds(e, offset),
        GROWTH * (np.array([0.1, 0.2]) + np.array([0.5, 0.5])) + FLOOR,
        rtol=1e-15,
    )


def test_an_error_held_above_the_bound_is_lost_at_its_joint_and_time():
    t = _times()
    e = np.zeros((t.size, 2))
    e[0] = [0.1, 0.1]
    bound = GROWTH * 0.1 + FLOOR
    e[400:, 1] = 2.0 * bound  # joint b from t = 0.4 s to the end
    lost = lost_tracking(t, e, np.zeros_like(e), NAMES)
    assert lost is not None
    assert (lost.joint, lost.t_lost) == (1, pytest.approx(0.4, abs=1e-12))
    assert lost.bound == pytest.approx(bound, rel=1e-15)
    assert "joint 'b'" in lost.message and "t=0.4 s" in lost.message


def test_an_excursion_shorter_than_the_window_is_not_lost():
    t = _times()
    e = np.zeros((t.size, 2))
    n = int(WINDOW * (t.size - 1))  # one period short of the window
    e[500 : 500 + n, 0] = 100.0
    assert may_be_lost(e)
    assert lost_tracking(t, e, np.zeros_like(e), NAMES) is None
    e[500 : 500 + n + 1, 0] = 100.0  # a full window
    assert lost_tracking(t, e, np.zeros_like(e), NAMES).joint == 0


def test_a_steady_error_within_the_floor_is_not_lost():
    # Regulation with no initial error: the steady error a disturbance
    # leaves (0.1 rad in the theory tests) is not lost tracking.
    t = _times()
    e = np.full((t.size, 2), 0.9 * FLOOR)
    e[0] = 0.0
    assert not may_be_lost(e)
    assert lost_tracking(t, e, np.zeros_like(e), NAMES) is None


class _Push(ftc.Controller):
    """A law that ignores the reference: a constant torque on joint 0."""

    def batch_torques(
        self, q, v, q_d, v_d, a_d, state=None, *, t=0.0, dt=None, w=None
    ):
        out = np.zeros_like(v)
        out[:, 0] = 2.0
        return out


@pytest.fixture
def spinner(tmp_path):
    # The shoulder turns about the vertical: nothing holds it back.
    return ftc.load_robot(write(tmp_path, arm_urdf(shoulder_axis="0 0 1")))


def test_simulate_reports_a_spinning_arm_as_lost(spinner):
    r = ftc.simulate(
        spinner,
        _Push(spinner),
        ftc.trajectories.Sinusoid(spinner, 0.1, 1.0),
        [0.05, 0.0],
        t_final=2.0,
        dt=1e-3,
        throw=False,
    )
    assert len(r) == 2001  # it reached t_final
    assert not r.success and r.status == LOST == 1
    assert r.status in STATUS_MESSAGES
    assert "joint 'shoulder'" in r.message and "tracking was lost" in r.message
    with pytest.raises(ftc.SimulationError, match="tracking was lost"):
        ftc.simulate(
            spinner,
            _Push(spinner),
            ftc.trajectories.Sinusoid(spinner, 0.1, 1.0),
            [0.05, 0.0],
            t_final=2.0,
            dt=1e-3,
        )


def test_ftc_track_exits_1_naming_the_joint_and_time(
    spinner, tmp_path, monkeypatch, capsys
):
    monkeypatch.setattr(
        track_cli, "build_controller", lambda args, robot, q: _Push(robot)
    )
    code = main(
        [
            "track",
            str(spinner.urdf_path),
            "--t-final",
            "2",
            "--no-figures",
            "--out",
            str(tmp_path / "out"),
        ]
    )
    out = capsys.readouterr().out
    assert code == 1
    assert "tracking was lost: the error of joint 'shoulder'" in out
    assert "from t=" in out
    # Published as the record of the failure, like a divergence.
    saved = ftc.Rollout.load(tmp_path / "out" / "rollout.npz")
    assert saved.status == LOST and not saved.success
