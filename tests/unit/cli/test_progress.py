"""Long jobs show progress on a terminal: ``ftc paper`` and ``ftc design``."""

from __future__ import annotations

import os
import sys

import pytest

from tests.terminal import run_on_a_terminal


def _env():
    # The child imports what this process imports (the installed package,
    # with its compiled engine), not the source tree.
    path = os.pathsep.join(sys.path)
    return dict(os.environ, PYTHONPATH=path, MPLBACKEND="Agg")


@pytest.mark.skipif(sys.platform == "win32", reason="needs a pty")
@pytest.mark.parametrize("quiet", [False, True])
def test_ftc_paper_shows_its_progress_unless_quiet(tmp_path, quiet):
    argv = ["paper", "--t-final", "0.05", "--no-figures", "--out", "o"]
    status, err = run_on_a_terminal(
        argv + (["--quiet"] if quiet else []), cwd=tmp_path, env=_env()
    )
    assert status == 0, err
    if quiet:
        assert err == ""
    else:  # four controllers, no figures: four steps, each named
        assert "ftc paper" in err and "4/4" in err and "CFPD+" in err


@pytest.mark.skipif(sys.platform == "win32", reason="needs a pty")
def test_ftc_design_shows_its_progress(tmp_path):
    argv = ["design", "paper_2dof", "--settle", "1.0", "--out", "o"]
    status, err = run_on_a_terminal(argv, cwd=tmp_path, env=_env())
    assert status in (0, 1), err  # 1: verified late, still a finished run
    assert "ftc design" in err and "3/3" in err


def test_no_progress_when_stderr_is_not_a_terminal(tmp_path, capsys):
    from finite_time_ctrl.cli import main

    assert (
        main(
            [
                "paper",
                "--t-final",
                "0.05",
                "--no-figures",
                "--out",
                str(tmp_path / "o"),
            ]
        )
        == 0
    )
    assert "ftc paper:" not in capsys.readouterr().err
