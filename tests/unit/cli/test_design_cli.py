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
    # --quiet: off a terminal a run longer than 5 s prints progress lines.
    status = main(
        ["design", "paper_2dof", *argv, "--quiet", "--out", str(tmp_path)]
    )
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


_FINGER = """
  <link name="finger"><inertial><origin xyz="0 0 -0.02"/>
    <mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5"
    iyz="0" izz="1e-5"/></inertial></link>
  <joint name="finger_joint" type="prismatic"><parent link="fore"/>
    <child link="finger"/><origin xyz="0 0 -0.5"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
"""


def test_design_locks_a_finger_and_says_how_to_track(tmp_path, capsys):
    """Observed: ftc design panda designed gains for a finger."""
    from tests.unit._urdf import arm_urdf, write

    urdf = write(tmp_path, arm_urdf(extra=_FINGER))
    out = tmp_path / "design"
    status = main(
        ["design", str(urdf), "--settle", "0.8", "--quiet", "--out", str(out)]
    )
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert "locking the gripper's joints finger_joint" in captured.err
    assert "finger_joint" not in captured.out.split("track with them")[0]
    assert (
        f"track with them: ftc track {urdf} --lock finger_joint --gains "
        f"{out / 'gains.json'}" in captured.out
    )
    report = json.loads((out / "design.json").read_text())
    assert report["locked_joints"] == ["finger_joint"]


def test_design_labels_a_prismatic_joint_in_metres_and_newtons(
    tmp_path, capsys
):
    """Observed: a prismatic joint was "80.0 N m", settled to "rad"."""
    from tests.unit._urdf import arm_urdf, write

    urdf = write(tmp_path, arm_urdf(elbow_type="prismatic"))
    status = main(
        [
            "design",
            str(urdf),
            "--settle",
            "0.8",
            "--quiet",
            "--out",
            str(tmp_path / "d"),
        ]
    )
    printed = capsys.readouterr().out
    assert status in (0, 1), printed
    rows = {line.split()[0]: line for line in printed.splitlines()[2:4]}
    assert rows["shoulder"].split()[1:4] == ["rad,", "N", "m"]
    assert rows["elbow"].split()[1:3] == ["m,", "N"]
    assert "settling to 0.001 rad or m" in printed
    report = json.loads((tmp_path / "d" / "design.json").read_text())
    assert report["units"][1] == {"error": "m", "effort": "N"}
