"""``ftc doctor`` and the one notice of a missing engine.

Before, ``ftc paper`` without the engine printed Python's raw warning (a
file path and a source line) where ``ftc track`` printed one clean line,
and nothing said whether the install had built the engine.
"""

from __future__ import annotations

import json
import warnings

import pytest

from finite_time_ctrl import engine
from finite_time_ctrl.cli import main
from finite_time_ctrl.exceptions import EngineUnavailableWarning

REASON = "it was not built: no C++ compiler was found (a test says so)"


@pytest.fixture
def no_engine(monkeypatch):
    monkeypatch.setattr(engine, "_state", {"core": None, "reason": REASON})


def test_doctor_reports_the_engine_and_the_extras(capsys):
    code = main(["doctor", "--json"])
    state = json.loads(capsys.readouterr().out)
    assert code == (0 if engine.available() else 1)
    assert state["engine"]["runs"] == engine.available()
    assert state["pin"] == __import__("pinocchio").__version__
    assert set(state["optional"]) >= {"mujoco", "distributed"}
    for found in state["optional"].values():
        assert found["installed"] or "pip install" in found["install"]


def test_doctor_says_why_the_engine_does_not_run(no_engine, capsys):
    assert main(["doctor"]) == 1
    out = capsys.readouterr().out
    assert "engine: does not run" in out and REASON in out


@pytest.mark.parametrize(
    "argv",
    [
        ["paper", "--t-final", "0.01", "--no-figures"],
        ["track", "paper_2dof", "--t-final", "0.01", "--no-figures"],
    ],
    ids=["paper", "track"],
)
def test_the_no_engine_notice_is_one_line_everywhere(
    argv, no_engine, capsys, tmp_path
):
    with warnings.catch_warnings():
        warnings.simplefilter("always", EngineUnavailableWarning)
        assert main([*argv, "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    notices = [line for line in err.splitlines() if REASON in line]
    assert notices == [
        f"ftc {argv[0]}: warning: finite_time_ctrl runs without its "
        f"compiled engine, on NumPy alone (slower, same results): {REASON}"
    ]
    assert ".py:" not in err  # no file and line of Python's display
