"""An unexpected error is one line and where to report it.

The traceback is printed only with ``ftc --debug``.
"""

from __future__ import annotations

import pytest

from finite_time_ctrl.cli import main
from finite_time_ctrl.cli import robots as robots_cli


def _broken(args):
    raise ZeroDivisionError("an internal\nbug")


@pytest.fixture
def broken(monkeypatch):
    monkeypatch.setattr(robots_cli, "run", _broken)


def test_an_internal_error_is_one_line_with_where_to_report(broken, capsys):
    assert main(["robots"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert (
        "ftc robots: internal error: ZeroDivisionError: an internal bug" in err
    )
    assert "please report it" in err and "ftc --debug robots" in err
    assert "Traceback" not in err


def test_debug_prints_the_traceback(broken, capsys):
    assert main(["--debug", "robots"]) == 1
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err
    assert err.rstrip().splitlines()[-1].startswith("ftc robots: internal")


def test_library_errors_stay_exit_2_without_a_traceback(tmp_path, capsys):
    path = tmp_path / "x.npz"
    path.write_bytes(b"not a zip")
    assert main(["view", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
