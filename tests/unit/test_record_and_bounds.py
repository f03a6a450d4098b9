"""Bounded memory (``record_every``, ``max_memory``) and the state bound.

NumPy scalars are valid for dt and t_final.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl._loop import STATE_BOUND, record_steps
from finite_time_ctrl._memory import record_bytes
from finite_time_ctrl.paper import GAINS, Q0
from finite_time_ctrl.trajectories import PaperTrajectory
from finite_time_ctrl.trajectories.base import Trajectory

ARRAYS = ("t", "q", "v", "tau", "q_d", "v_d", "a_d", "e", "de")


def _fidc(arm):
    return ftc.FIDC(arm, **GAINS["fidc"])


def test_a_horizon_that_does_not_fit_is_refused_before_allocating():
    """Observed: t_final=1e6 at 1 ms grew to 24 GB and was killed.

    In a subprocess limited to 4 GB of address space, with a timeout:
    before the check, the preallocation failed (MemoryError) or was
    killed; now a SettingError comes before any allocation.
    """
    code = textwrap.dedent(
        """
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
        import finite_time_ctrl as ftc
        from finite_time_ctrl.paper import GAINS, Q0
        from finite_time_ctrl.trajectories import PaperTrajectory
        arm = ftc.load_robot("paper_2dof")
        try:
            ftc.simulate(arm, ftc.FIDC(arm, **GAINS["fidc"]),
                         PaperTrajectory(), Q0, t_final=1e6, dt=1e-3)
        except ftc.SettingError as err:
            print(err)
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    message = done.stdout.strip()
    assert "\n" not in message
    # 1e9 + 1 samples of 136 bytes (see the next test): 127 GiB.
    assert "1000000001 samples would take about 127 GiB" in message
    assert "above max_memory=2 GiB" in message
    assert "record_every=K (K=64 fits" in message
    assert "shorten t_final" in message and "raise max_memory" in message


def test_the_estimate_is_the_memory_of_the_arrays(paper_arm):
    """One rollout: its arrays are views of the loop's record (N = 1)."""
    ro = ftc.simulate(
        paper_arm,
        _fidc(paper_arm),
        PaperTrajectory(),
        Q0,
        t_final=0.05,
        dt=1e-3,
    )
    held = sum(getattr(ro, name).nbytes for name in ARRAYS)
    assert record_bytes(50, 1, 1, 2, 2, False) == held


def test_the_estimate_of_a_batch_counts_the_record_and_the_copies(
    paper_arm,
):
    q0 = np.array([Q0, Q0, Q0])
    ros = ftc.simulate_batch(
        paper_arm,
        _fidc(paper_arm),
        PaperTrajectory(),
        q0,
        t_final=0.05,
        dt=1e-3,
    )
    rollouts = sum(getattr(ro, n).nbytes for ro in ros for n in ARRAYS)
    # The loop's record, alive while the members' copies are made:
    # q, v, tau, q_d, v_d, a_d of 3 members, 51 rows, 2 + 2 coordinates.
    loop = 51 * 3 * 8 * (2 * 2 + 4 * 2)
    # The one time vector t is shared in the estimate, copied per member
    # in the rollouts: the estimate counts it once.
    assert record_bytes(50, 1, 3, 2, 2, False) == loop + rollouts - 2 * 408


def test_the_suggested_decimation_fits(paper_arm):
    ctrl, traj = _fidc(paper_arm), PaperTrajectory()
    limit = 20_000  # [bytes]; the full record of 1001 samples is 136 kB
    with pytest.raises(ftc.SettingError) as info:
        ftc.simulate(
            paper_arm, ctrl, traj, Q0, t_final=1.0, dt=1e-3, max_memory=limit
        )
    k = int(str(info.value).split("(K=")[1].split(" ")[0])
    ro = ftc.simulate(
        paper_arm,
        ctrl,
        traj,
        Q0,
        t_final=1.0,
        dt=1e-3,
        max_memory=limit,
        record_every=k,
    )
    assert len(ro) == len(record_steps(1000, k))
    assert ro.t[-1] == pytest.approx(1.0) and ro.settings["record_every"] == k


def test_a_decimated_record_is_every_kth_row_of_the_full_one(paper_arm):
    """The loop runs every period either way; only the record differs, so
    the rows kept are the full record's, bit for bit."""
    ctrl, traj = _fidc(paper_arm), PaperTrajectory()
    kwargs = dict(t_final=0.1, dt=1e-3, saturate=True)
    full = ftc.simulate(paper_arm, ctrl, traj, Q0, **kwargs)
    dec = ftc.simulate(paper_arm, ctrl, traj, Q0, record_every=7, **kwargs)
    rows = list(range(0, 101, 7)) + [100]
    for name in ARRAYS + ("saturated",):
        np.testing.assert_array_equal(
            getattr(dec, name), getattr(full, name)[rows], err_msg=name
        )


def _unstable(arm, kp=1e5, kd=1e3):
    # Kd * dt = 10 > 2 at dt = 10 ms: the velocity leaves the state bound
    # after the second period (see tests/unit/test_simulate.py).
    return ftc.IDC(arm, Kp=kp, Kd=kd)


def test_a_failed_member_keeps_its_last_good_instant(paper_arm):
    """It failed between record steps: its last row is that instant."""
    traj, kwargs = PaperTrajectory(), dict(t_final=0.5, dt=0.01, throw=False)
    full = ftc.simulate(paper_arm, _unstable(paper_arm), traj, Q0, **kwargs)
    stable = ftc.IDC(paper_arm, Kp=50.0, Kd=20.0)
    batch = ftc.simulate_batch(
        paper_arm,
        [stable, _unstable(paper_arm)],
        traj,
        np.array([Q0, Q0]),
        record_every=5,
        **kwargs,
    )
    assert not full.success and len(full) == 2  # t = 0 and 10 ms
    assert not batch[1].success
    for name in ARRAYS:
        np.testing.assert_array_equal(
            getattr(batch[1], name), getattr(full, name), err_msg=name
        )
    # The other member's record is untouched by the failed one's row.
    alone = ftc.simulate(paper_arm, stable, traj, Q0, record_every=5, **kwargs)
    assert batch[0].success
    for name in ARRAYS:
        np.testing.assert_allclose(
            getattr(batch[0], name),
            getattr(alone, name),
            rtol=0,
            atol=1e-12,
            err_msg=name,
        )


def test_a_huge_period_does_not_report_success(paper_arm):
    """Observed: --dt 5 --t-final 10 reported success with |e| = 6.5e12."""
    ro = ftc.simulate(
        paper_arm,
        _fidc(paper_arm),
        PaperTrajectory(),
        Q0,
        t_final=10.0,
        dt=5.0,
        throw=False,
    )
    assert not ro.success
    assert "diverged at t=5 s" in ro.message
    assert "state bound is |x| <= 1e+06" in ro.message
    assert np.all(np.abs(ro.v) <= STATE_BOUND)


class _Jump:
    """A plant that puts joint 2's velocity at ``value`` after one step."""

    nq = nv = 2

    def __init__(self, value):
        self.value = value

    def step(self, q, v, tau, dt):
        v = v.copy()
        v[:, 1] = self.value
        return q, v


@pytest.mark.parametrize(
    "value, fails",
    [
        (STATE_BOUND, False),
        (np.nextafter(STATE_BOUND, np.inf), True),
        (-np.nextafter(STATE_BOUND, np.inf), True),
        (np.nan, True),
        (np.inf, True),
    ],
)
def test_the_state_bound_is_where_the_loop_and_the_message_say(
    paper_arm, value, fails
):
    ro = ftc.simulate(
        _Jump(value),
        _fidc(paper_arm),
        PaperTrajectory(),
        Q0,
        t_final=0.003,
        dt=1e-3,
        throw=False,
    )
    assert ro.success is not fails
    if fails:
        assert "velocity of joint 'joint2' (index 1)" in ro.message
        assert len(ro) == 1


class _NaNAtTheEnd(Trajectory):
    """A reference whose acceleration is NaN at t = 3 ms only."""

    nq = nv = 2
    t_end = 1.0

    def evaluate(self, t):
        a = np.where(np.isclose(t, 0.003)[:, None], np.nan, np.zeros((1, 2)))
        return np.zeros((t.size, 2)), np.zeros((t.size, 2)), a


def test_a_non_finite_last_torque_is_not_a_success(paper_arm):
    """The last torque is never applied: the state check cannot see it."""
    ro = ftc.simulate(
        paper_arm,
        _fidc(paper_arm),
        _NaNAtTheEnd(),
        [0.1, 0.1],
        t_final=0.003,
        dt=1e-3,
        throw=False,
    )
    assert not ro.success
    assert "torque at t=0.003 s is not finite" in ro.message


def test_numpy_scalars_are_valid_settings(paper_arm):
    """np.float32(0.01) means 0.01, not 0.009999999776."""
    ro = ftc.simulate(
        paper_arm,
        _fidc(paper_arm),
        PaperTrajectory(),
        Q0,
        t_final=np.int64(1),
        dt=np.float32(0.01),
    )
    assert len(ro) == 101 and ro.settings["dt"] == 0.01


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"record_every": 0}, r"record_every must be an integer >= 1"),
        ({"record_every": 2.0}, r"got record_every=2\.0"),
        ({"max_memory": -1}, r"max_memory must be a number of bytes > 0"),
        ({"max_memory": float("nan")}, r"max_memory=nan"),
    ],
)
def test_bad_record_settings_are_setting_errors(paper_arm, kwargs, match):
    with pytest.raises(ftc.SettingError, match=match):
        ftc.simulate(
            paper_arm,
            _fidc(paper_arm),
            PaperTrajectory(),
            Q0,
            t_final=0.01,
            dt=1e-3,
            **kwargs,
        )
