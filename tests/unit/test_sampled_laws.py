"""SampledFIDC and ImplicitCTSM: the contract of laws that know T."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.paper import GAINS, Q0
from finite_time_ctrl.trajectories import PaperTrajectory

LAWS = {
    "sfidc": (ftc.SampledFIDC, GAINS["fidc"]),
    "ictsm": (ftc.ImplicitCTSM, GAINS["ctsm"]),
}


def _law(name, robot, **changes):
    cls, gains = LAWS[name]
    return cls(robot, **{**gains, **changes})


@pytest.mark.parametrize("name", LAWS)
def test_the_law_runs_at_the_loops_period(name, paper_arm):
    """No period is built in: the same law object runs at 1 ms and 2 ms,
    and each loop's torques are those of its own period (a law fixed at
    1 ms would give the 1 ms torque at t = 0 in the 2 ms loop too)."""
    law = _law(name, paper_arm)
    runs = {
        dt: ftc.simulate(
            paper_arm, law, PaperTrajectory(), Q0, t_final=0.02, dt=dt
        )
        for dt in (1e-3, 2e-3)
    }
    for dt, ro in runs.items():
        assert ro.success
        # The torque at t = 2 ms, computed alone with that loop's history.
        state = law.init_state(1)
        k = round(2e-3 / dt)
        for j in range(k):
            args = (ro.q[j : j + 1], ro.v[j : j + 1])
            ref = (ro.q_d[j : j + 1], ro.v_d[j : j + 1], ro.a_d[j : j + 1])
            state = law.update_state(state, *args, *ref, dt=dt)
        args = (ro.q[k : k + 1], ro.v[k : k + 1])
        ref = (ro.q_d[k : k + 1], ro.v_d[k : k + 1], ro.a_d[k : k + 1])
        tau = law.batch_torques(*args, *ref, state, dt=dt)[0]
        np.testing.assert_allclose(ro.tau[k], tau, rtol=1e-12, atol=0)
    assert np.abs(runs[1e-3].tau[0] - runs[2e-3].tau[0]).max() > 1e-3


@pytest.mark.parametrize("bad", [None, 0.0, -1e-3, float("nan"), "x", True])
def test_a_torque_needs_a_positive_period(bad, paper_arm):
    law = _law("sfidc", paper_arm)
    with pytest.raises(ftc.SettingError, match="dt must be a finite"):
        law.torque(
            np.zeros(2),
            np.zeros(2),
            np.ones(2),
            np.zeros(2),
            np.zeros(2),
            dt=bad,
        )


@pytest.mark.parametrize("name", LAWS)
def test_repr_pickle_and_reuse(name, paper_arm):
    law = _law(name, paper_arm)
    assert "dt" not in repr(law)
    again = pickle.loads(pickle.dumps(law))
    assert repr(again) == repr(law)
    a, b = (
        ftc.simulate(paper_arm, c, PaperTrajectory(), Q0, t_final=0.1, dt=1e-3)
        for c in (law, again)
    )
    np.testing.assert_array_equal(a.tau, b.tau)


def test_a_batch_of_stacked_gains_is_each_members_rollout(paper_arm):
    laws = [
        _law("sfidc", paper_arm),
        _law("sfidc", paper_arm, Kp=(80.0, 60.0)),
    ]
    traj = PaperTrajectory()
    batch = ftc.simulate_batch(
        paper_arm, laws, traj, np.tile(Q0, (2, 1)), t_final=0.2, dt=1e-3
    )
    for law, ro in zip(laws, batch):
        one = ftc.simulate(paper_arm, law, traj, Q0, t_final=0.2, dt=1e-3)
        # A batch takes Newton steps until every member has converged, so
        # a member may take one more than alone: its torque then differs
        # by a correction below the stopping test, |r| <= 8e-16 (1 + |q|)
        # ~ 3e-15 rad on y, i.e. r / T^2 ~ 3e-9 rad/s^2 through M (entries
        # < 11 on this arm): < 5e-8 N m. The motion differs by T^2 / 2 of
        # that per period, 1.5e-15 rad, which the law's memory magnifies:
        # its hold-offset estimate divides position differences by T^3
        # (x 1e9, then x T^2 / 12). The trajectories must still agree far
        # below the law's target accuracy of 1e-10 rad.
        np.testing.assert_allclose(ro.tau, one.tau, rtol=0, atol=5e-8)
        np.testing.assert_allclose(ro.q, one.q, rtol=0, atol=1e-10)


@pytest.mark.parametrize("name", LAWS)
def test_ftc_track_runs_the_law_at_its_dt(name, tmp_path):
    out = tmp_path / name
    status = main(
        [
            "track",
            "paper_2dof",
            "--controller",
            name,
            "--dt",
            "2e-3",
            "--t-final",
            "0.5",
            "--no-figures",
            "--out",
            str(out),
        ]
    )
    assert status == 0
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["settings"]["dt"] == 0.002


def test_ftc_compare_runs_the_sampled_laws_at_its_dt(tmp_path):
    """The defect: ``ftc compare --dt 0.002`` exited 2, "ImplicitCTSM was
    built for dt=0.001" (the laws were built with their default period)."""
    out = tmp_path / "cmp"
    status = main(
        [
            "compare",
            "--controllers",
            "sfidc,ictsm",
            "--scenarios",
            "nominal",
            "--seeds",
            "1",
            "--dt",
            "0.002",
            "--t-final",
            "0.2",
            "--executor",
            "in-process",
            "--no-figures",
            "--quiet",
            "--out",
            str(out),
        ]
    )
    assert status == 0
    import pandas as pd

    table = pd.read_parquet(out / "table.parquet")
    assert set(table["controller"]) == {"sfidc", "ictsm"}
    assert table["success"].all()
