"""A recorded reference must meet the run.

A CSV timestamped from t = 1000 s with ``--t-final 2`` held its first
sample, exited 0 and reported |e| = 4.9e-10: the run covered none of the
samples.
"""

from __future__ import annotations

import warnings

import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.exceptions import TrajectoryError, TrajectoryWarning
from finite_time_ctrl.trajectories import SampledTrajectory, check_coverage


def _csv(tmp_path, t0, t1):
    path = tmp_path / "ref.csv"
    path.write_text(f"t,q1,q2\n{t0},0.1,0.2\n{t1},0.3,0.4\n")
    return path


def test_a_file_after_the_run_is_one_line_and_exit_2(tmp_path, capsys):
    path = _csv(tmp_path, 1000.0, 1002.0)
    code = main(
        [
            "track",
            "paper_2dof",
            "--trajectory",
            "file",
            "--file",
            str(path),
            "--t-final",
            "2",
            "--no-figures",
            "--out",
            str(tmp_path / "out"),
        ]
    )
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1
    assert (
        f"{path}: its samples cover t in [1000, 1002] s but the run is t in "
        "[0, 2] s: it would track none of them (the reference holds its "
        "first sample throughout)" in err
    )
    assert not (tmp_path / "out" / "rollout.npz").exists()


@pytest.fixture(scope="module")
def arm():
    return ftc.load_robot("paper_2dof")


def test_a_run_past_the_last_sample_warns_what_is_held(arm, tmp_path):
    ref = SampledTrajectory.from_file(arm, _csv(tmp_path, 0.0, 1.0))
    with pytest.warns(
        TrajectoryWarning,
        match=r"holds the last sample over \(1, 3\] s",
    ):
        check_coverage(ref, 3.0)


def test_a_late_start_warns_and_a_covering_file_says_nothing(arm, tmp_path):
    late = SampledTrajectory.from_file(arm, _csv(tmp_path, 0.5, 4.0))
    with pytest.warns(TrajectoryWarning, match=r"over \[0, 0.5\) s"):
        check_coverage(late, 3.0)
    covering = SampledTrajectory.from_file(arm, _csv(tmp_path, 0.0, 4.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_coverage(covering, 3.0)


def test_a_file_before_the_run_is_refused_too(arm, tmp_path):
    ref = SampledTrajectory.from_file(arm, _csv(tmp_path, -5.0, -1.0))
    with pytest.raises(TrajectoryError, match="holds its last sample"):
        check_coverage(ref, 2.0)
