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


def _law(name, robot, dt=1e-3, **changes):
    cls, gains = LAWS[name]
    return cls(robot, dt=dt, **{**gains, **changes})


@pytest.mark.parametrize("name", LAWS)
def test_a_loop_at_another_period_is_refused(name, paper_arm):
    law = _law(name, paper_arm, dt=1e-3)
    with pytest.raises(ftc.SettingError, match=r"dt=0.001 s but the loop"):
        ftc.simulate(
            paper_arm, law, PaperTrajectory(), Q0, t_final=0.01, dt=2e-3
        )


@pytest.mark.parametrize("bad", [0.0, -1e-3, float("nan"), "x", True])
def test_the_period_must_be_a_positive_number(bad, paper_arm):
    with pytest.raises(ftc.SettingError, match="dt must be a finite"):
        _law("sfidc", paper_arm, dt=bad)


@pytest.mark.parametrize("name", LAWS)
def test_repr_pickle_and_reuse(name, paper_arm):
    law = _law(name, paper_arm)
    assert repr(law).endswith(", dt=0.001)")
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
    with pytest.raises(ftc.SettingError, match="share one control period"):
        ftc.simulate_batch(
            paper_arm,
            [laws[0], _law("sfidc", paper_arm, dt=2e-3)],
            traj,
            np.tile(Q0, (2, 1)),
            t_final=0.2,
            dt=1e-3,
        )


@pytest.mark.parametrize("name", LAWS)
def test_ftc_track_offers_the_law_at_its_dt(name, tmp_path):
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
    assert "dt=0.002" in json.dumps(doc)
