"""examples/cpp_loop builds on the C++ library and tracks as simulate does.

The example is configured with ``python -m finite_time_ctrl.cmake_dir``'s
prefixes (the wheel's ``finite_time_ctrlConfig.cmake`` and the pin wheel's
Pinocchio), built with the system compiler and run: a 1 kHz FIDC loop of
3 s on the paper's arm, its plant Pinocchio's ABA stepped by RK4 in the
example itself. Its final tracking error must be Python's
``simulate(..., saturate=True)`` of the same loop (the same law, gains,
reference, RK4 plant, one step per period, from the same start).

Tolerance: the two loops run the same law twin, but the example's plant
and reference are its own C++ (libm's sin and cos against NumPy's, Eigen's
arithmetic against NumPy's), an ulp apart per call at most. A finite-time
law is not Lipschitz at zero error, so such differences grow; as in
docs/performance.md, the bound is ten times the loop's own sensitivity,
the largest final-error difference of NumPy rollouts from starts an ulp
or so apart (1e-15 rad), with a floor of 1e-13 rad for a sensitivity that
rounds to nothing. Measured 2026-12-22: the example's final error
(-1.0e-9, 6.0e-11 rad) is simulate's bit for bit, the sensitivity rounds
below the floor, and Kp 10 % off moves the error by about 2e-10 rad
(test_a_wrong_gain_moves_the_error).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.plants import PinocchioPlant
from finite_time_ctrl.trajectories import Sinusoid

from ._cmake import build, needs_cmake, run

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "cpp_loop"
URDF = ROOT / "robots" / "paper_2dof.urdf"
# The example's defaults (main.cpp), which this test does not repeat on
# its command line except where it changes one.
T_FINAL, DT = 3.0, 1e-3  # [s]
KP, KD, A1 = 50.0, 25.0, 0.5
AMPLITUDE, FREQUENCY = 0.5, 2.0  # [rad], [rad/s]
Q0 = np.array([0.2, -0.1])  # [rad]
FLOOR = 1e-13  # [rad]

pytestmark = needs_cmake


@pytest.fixture(scope="module")
def program(tmp_path_factory):
    """Configure and build the example; return it and its commands."""
    build_dir = tmp_path_factory.mktemp("cpp_loop")
    commands = build(EXAMPLE, build_dir)
    exe = build_dir / "cpp_loop"
    assert exe.is_file()
    return exe, commands


def final_error_of(exe, *args):
    out = run([exe, URDF, *args])
    match = re.search(r"final tracking error at t=\S+ s \[rad\]:(.*)", out)
    assert match, out
    return np.array([float(x) for x in match.group(1).split()])


def python_final_error(q0, Kp=KP):
    robot = ftc.load_robot("paper_2dof")
    r = ftc.simulate(
        PinocchioPlant(robot, substeps=1, integrator="rk4"),
        ftc.FIDC(robot, Kp=Kp, Kd=KD, a1=A1),
        Sinusoid(robot, amplitude=AMPLITUDE, frequency=FREQUENCY),
        q0,
        t_final=T_FINAL,
        dt=DT,
        saturate=True,
        engine="numpy",
    )
    return r.q[-1] - r.q_d[-1]


def tolerance():
    """Ten times the loop's sensitivity to an ulp-sized change of q0."""
    e = python_final_error(Q0)
    spread = max(
        float(np.max(np.abs(python_final_error(Q0 + d) - e)))
        for d in (np.array([1e-15, 0.0]), np.array([0.0, -1e-15]))
    )
    return e, max(10.0 * spread, FLOOR)


def test_the_example_tracks_as_simulate(program):
    exe, _ = program
    got = final_error_of(exe)
    expected, tol = tolerance()
    assert np.max(np.abs(got - expected)) <= tol, (got, expected, tol)
    # It did track: the error is the converged loop's, not the start's.
    assert np.max(np.abs(got)) < 1e-6


def test_a_wrong_gain_moves_the_error(program):
    """The comparison can tell: another Kp moves the error beyond tol."""
    exe, _ = program
    expected, tol = tolerance()
    got = final_error_of(exe, "Kp=55")
    assert np.max(np.abs(got - expected)) > 100 * tol


def test_the_example_keeps_the_library_flags(program):
    """No -march=native, and Pinocchio's definitions, as the engine's."""
    _, commands = program
    (main,) = [c for c in commands if c["file"].endswith("main.cpp")]
    flags = main.get("command") or " ".join(main["arguments"])
    assert "-march=native" not in flags
    assert "PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION" in flags
