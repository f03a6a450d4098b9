"""Long jobs show progress on a terminal: ``ftc paper`` and ``ftc design``."""

from __future__ import annotations

import os
import sys
import time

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


def test_off_a_terminal_ftc_prints_lines_not_a_bar(tmp_path, capsys):
    """Off a terminal: no bar codes, and no line before the interval."""
    from finite_time_ctrl import progress
    from finite_time_ctrl.cli import main

    # No line is due during the run, however slow the machine.
    progress.INTERVAL, before = 1e9, progress.INTERVAL
    try:
        code = main(
            [
                "paper",
                "--t-final",
                "0.05",
                "--no-figures",
                "--out",
                str(tmp_path / "o"),
            ]
        )
    finally:
        progress.INTERVAL = before
    assert code == 0
    err = capsys.readouterr().err
    assert "ftc paper:" not in err and "\r" not in err


def test_off_a_terminal_a_long_job_prints_a_line_every_interval():
    """Observed: ``ftc compare`` printed nothing for 4.5 min off a tty."""
    import io

    from finite_time_ctrl.progress import ProgressLines

    out = io.StringIO()
    lines = ProgressLines(
        40, desc="ftc compare", unit="member", interval=0.01, file=out
    )
    lines.update(12)
    lines.set_postfix_str("scenario friction")
    deadline = time.monotonic() + 60  # waits for lines, not for a time
    while out.getvalue().count("\n") < 2:
        assert time.monotonic() < deadline, out.getvalue()
        time.sleep(0.01)
    lines.close()
    lines.close()
    first = out.getvalue().splitlines()[0]
    assert first.startswith("ftc compare: 12/40 members (30 %) after ")
    assert "left: scenario friction" in first
    n = out.getvalue().count("\n")
    time.sleep(0.05)
    assert out.getvalue().count("\n") == n  # closed: no more lines


def test_a_library_call_off_a_terminal_stays_silent(capsys):
    from finite_time_ctrl import progress

    bar = progress.progress_bar(3, desc="study", unit="member")
    assert not isinstance(bar, progress.ProgressLines)
    bar.update(3)
    bar.close()
    assert capsys.readouterr().err == ""


def test_a_refused_output_leaves_no_progress_thread(tmp_path):
    """A progress thread made before the output was refused printed on."""
    import threading

    from finite_time_ctrl.cli import main

    taken = tmp_path / "a_file"
    taken.write_text("x")
    assert main(["paper", "--no-figures", "--out", str(taken)]) == 2
    assert [t for t in threading.enumerate() if t.name == "progress"] == []
