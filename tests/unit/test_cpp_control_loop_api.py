"""ftc::ControlLoop from C++ refuses what the Python ControlLoop refuses.

tests/unit/cpp_api/main.cpp, built against the installed library, prints
each case of the C++ API's contract on a line: the refusals (each
``std::invalid_argument`` must name the culprit and the valid range), the
instants skipped, and one FIDC torque, which must be the Python law's at
the same state and reference (the same twin runs: the per-call contract of
docs/performance.md, 1e-12 relative).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import finite_time_ctrl as ftc

from ._cmake import build, needs_cmake, run

ROOT = Path(__file__).resolve().parents[2]
URDF = ROOT / "robots" / "paper_2dof.urdf"

pytestmark = needs_cmake


@pytest.fixture(scope="module")
def lines(tmp_path_factory):
    build_dir = tmp_path_factory.mktemp("cpp_api")
    build(Path(__file__).parent / "cpp_api", build_dir)
    out = run([build_dir / "api_checks", URDF])
    return dict(line.split(": ", 1) for line in out.splitlines())


@pytest.mark.parametrize(
    "case, message",
    [
        ("unknown law", r"no law named 'fidcx'; it has fidc, idc"),
        ("wrapping law", r"runs fidc, idc, ctsm, cfpd, pid; .*sampled_fidc"),
        ("unknown gain", r"has no gain 'Kq'; its gains are Kp, Kd"),
        ("missing gain", r"'a2', which was not given"),
        ("gain size", r"'Kp' must have shape \(nv,\) = \(2,\); got 3"),
        ("zero dt", r"dt must be a finite period > 0"),
        ("negative limit", r"effort_limit entries must be >= 0 .* -1"),
        ("q size", r"q has 3 entries but the robot has nq=2"),
        ("tau size", r"tau_out has 3 entries but the robot has nv=2"),
        ("q nan", r"q must be finite; q\[1\] = nan"),
        ("v inf", r"v must be finite; v\[0\] = inf"),
        ("t nan", r"t must be finite"),
        ("t again", r"t=0.010400 s is not after the last call's instant"),
        ("t back", r"t=0.005000 s is not after the last call's instant"),
    ],
)
def test_refusals_name_the_culprit(lines, case, message):
    outcome = lines[case]
    assert outcome.startswith("refused: "), outcome
    assert re.search(message, outcome), outcome


def test_a_refused_call_changes_nothing(lines):
    """The last reference stays the accepted call's (t = 0.020 s)."""
    assert lines["refused step"].startswith("refused: q must be finite")
    assert lines["early step"].startswith("refused: t=0.019000 s")
    assert float(lines["q_d after refusals"]) == 0.020


def test_reset_and_missed(lines):
    assert lines["missed"] == "2"  # instants 11 and 12, between 10 and 13
    assert lines["t after reset"] == "accepted"
    assert lines["missed after reset"] == "0"
    assert lines["laws"].split() == ["fidc", "idc", "ctsm", "cfpd", "pid"]


def test_the_torque_is_the_python_laws(lines):
    robot = ftc.load_robot("paper_2dof")
    law = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    zero = np.zeros(2)
    expected = law.torque(
        np.array([0.3, -0.2]), np.array([0.1, 0.05]), zero, zero, zero
    )
    got = np.array([float(x) for x in lines["torque"].split()])
    scale = max(1.0, float(np.max(np.abs(expected))))
    assert np.max(np.abs(got - expected)) <= 1e-12 * scale, (got, expected)
