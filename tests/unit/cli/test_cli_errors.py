"""Bad input on the command line: one line on stderr, exit status 2."""

from __future__ import annotations

import subprocess
import sys

import pytest

import finite_time_ctrl as ftc

CASES = [
    (["track", "paper_2dof", "--dt", "-1"], r"dt must be a finite number > 0"),
    (
        ["track", "paper_2dof", "--dt", "1e-3", "--t-final", "0.0105"],
        r"integer multiple of dt",
    ),
    (["track", "pnda"], r"did you mean panda"),
    (["view", "no_such_rollout.npz"], r"no_such_rollout\.npz"),
    (["paper", "--no-figures", "--out", "a_file"], r"File exists.*a_file"),
    # Observed: each was an internal error (an OverflowError, or NaN from
    # the damping's relaxation rate).
    (
        ["track", "paper_2dof", "--dt", "5e-324"],
        r"--t-final / --dt must be at most 2\*\*53 periods.*--dt=5e-324",
    ),
    (
        ["track", "paper_2dof", "--t-final", "1e308"],
        r"--t-final / --dt must be at most 2\*\*53 periods.*1e\+308",
    ),
    (
        ["track", "paper_2dof", "--friction", "1e308"],
        r"--friction must be a finite number in \[0, 1e\+09\]",
    ),
    (
        ["design", "paper_2dof", "--settle", "1e308", "--out", "o"],
        r"--settle 1e\+308 asks for a verification over 2 T\* \+ 1 = inf s",
    ),
]


@pytest.mark.parametrize("argv, match", CASES, ids=lambda x: str(x)[:40])
def test_bad_input_is_one_line_and_exit_2(argv, match, tmp_path):
    (tmp_path / "a_file").write_text("the user's file")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "finite_time_ctrl",
            *argv,
            *(["--out", str(tmp_path)] if argv[0] == "track" else []),
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
        check=False,
    )
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"ftc {argv[0]}: error:")
    assert __import__("re").search(match, lines[0]), lines[0]
    assert (tmp_path / "a_file").read_text() == "the user's file"


def test_track_checks_its_output_directory_before_simulating(tmp_path):
    (tmp_path / "taken").write_text("x")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "finite_time_ctrl",
            "track",
            "paper_2dof",
            "--t-final",
            "50",
            "--out",
            str(tmp_path / "taken"),
        ],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    # 50 s of rollout would take ~2 s; the refusal comes before it, and
    # nothing was printed about a finished rollout.
    assert done.returncode == 2 and "File exists" in done.stderr
    assert "reached t_final" not in done.stdout


def test_setting_errors_are_typed_and_value_errors(paper_arm):
    ctrl = ftc.IDC(paper_arm, Kp=1.0, Kd=1.0)
    traj = ftc.trajectories.PaperTrajectory()
    with pytest.raises(ftc.SettingError, match="substeps"):
        ftc.simulate(
            paper_arm, ctrl, traj, [0, 0], t_final=1, dt=0.1, substeps=0
        )
    assert issubclass(ftc.SettingError, ValueError)
    assert issubclass(ftc.RolloutFileError, ValueError)
