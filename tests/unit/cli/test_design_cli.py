"""``ftc design`` as a user runs it: design, verify, write, then track."""

from __future__ import annotations

import json

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main


def test_design_writes_gains_that_ftc_track_reads(tmp_path, capsys):
    out = tmp_path / "design"
    status = main(
        [
            "design",
            "paper_2dof",
            "--settle",
            "0.8",
            "--effort-budget",
            "0.5",
            "--accuracy",
            "1e-8",
            "--out",
            str(out),
        ]
    )
    printed = capsys.readouterr().out
    assert status == 0, printed
    report = json.loads((out / "design.json").read_text())
    assert report["verified"] is True
    gains = json.loads((out / "gains.json").read_text())
    assert set(gains) == {"Kp", "Kd", "a1"}
    assert report["gains"] == gains
    np.testing.assert_allclose(report["predicted_settling_time"], 0.8)
    effort = report["effort"]
    cap = np.array(effort["limit"])
    assert np.all(np.array(report["simulated_peak_abs_tau"]) <= cap)
    assert effort["fastest_speedup"] >= 1.0
    assert "fastest uniform speed-up" in printed
    assert "largest dt" in printed
    # ftc track runs the rollout the design was verified on.
    status = main(
        [
            "track",
            "paper_2dof",
            "--gains",
            str(out / "gains.json"),
            "--t-final",
            str(report["t_final"]),
            "--no-figures",
            "--out",
            str(tmp_path / "track"),
        ]
    )
    assert status == 0
    ro = ftc.Rollout.load(tmp_path / "track" / "rollout.npz")
    assert ftc.metrics.settling_time(ro, 1e-3) == pytest.approx(
        report["simulated_settling_time"], abs=0
    )


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--settle", "0.05", "--effort-budget", "0.01"], "fastest design"),
        (["--settle", "0.5", "--t-final", "0.2"], "--t-final must exceed"),
        (["--settle", "0.5", "--a1", "1.5"], "open interval"),
        (
            ["--settle", "0.5", "--effort-budget", "0.5"]
            + ["--effort-limits", "1,2,3"],
            "has 3 values but the robot has 2",
        ),
        (
            ["--settle", "0.5", "--effort-budget", "0.5"]
            + ["--effort-limits", "100,0"],
            "finite limit > 0",
        ),
    ],
)
def test_design_errors_are_one_line_and_exit_2(argv, match, tmp_path, capsys):
    status = main(["design", "paper_2dof", *argv, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert status == 2
    assert match in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "gains.json").exists()


@pytest.mark.parametrize("bad", ["-1", "nan", "x"])
def test_design_settle_must_be_positive(bad, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["design", "paper_2dof", "--settle", bad])
    assert exit_.value.code == 2
    assert "must be a finite number > 0" in capsys.readouterr().err


@pytest.mark.parametrize("option", ["--initial-offset", "--a1"])
def test_design_numbers_must_be_finite(option, capsys, tmp_path):
    argv = ["design", "paper_2dof", "--settle", "1", option, "nan"]
    try:  # refused by argparse (SystemExit) or by the command (exit 2)
        status = main([*argv, "--out", str(tmp_path / "d")])
    except SystemExit as exit_:
        status = exit_.code
    assert status == 2
    err = capsys.readouterr().err
    assert "must be a finite number" in err and option in err
