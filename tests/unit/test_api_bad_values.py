"""Bad values given to the Python API are typed library errors.

Before, ``q0="ab"`` was NumPy's ValueError, ``load_robot(5)`` a TypeError
from ``os.fspath`` and ``t_final=1e308`` an OverflowError from
``round(t_final / dt)``: nothing a caller could catch as this library's.
"""

from __future__ import annotations

import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.trajectories import PaperTrajectory, Quintic, Sinusoid


@pytest.fixture(scope="module")
def arm():
    return ftc.load_robot("paper_2dof")


@pytest.fixture(scope="module")
def ctrl(arm):
    return ftc.FIDC(arm, Kp=[50, 40], Kd=[25, 20], a1=0.5)


def _simulate(arm, ctrl, q0=(0.0, 0.0), v0=None, **kw):
    kw = {"t_final": 0.01, "dt": 1e-3, **kw}
    return ftc.simulate(arm, ctrl, PaperTrajectory(), q0, v0, **kw)


CASES = {
    "q0 text": (
        lambda a, c: _simulate(a, c, q0="ab"),
        ftc.SettingError,
        "q0 must be numbers; got the text 'ab'",
    ),
    "q0 list of text": (
        lambda a, c: _simulate(a, c, q0=["a", "b"]),
        ftc.SettingError,
        r"q0 must be numbers; got \['a', 'b'\]",
    ),
    "v0 object": (
        lambda a, c: _simulate(a, c, v0=object()),
        ftc.SettingError,
        "v0 must be numbers",
    ),
    "batch q0 text": (
        lambda a, c: ftc.simulate_batch(
            a, c, PaperTrajectory(), [["a", "b"]], t_final=0.01, dt=1e-3
        ),
        ftc.SettingError,
        "q0 must be numbers",
    ),
    "t_final overflows": (
        lambda a, c: _simulate(a, c, t_final=1e308),
        ftc.SettingError,
        r"t_final / dt must be at most 2\*\*53 periods",
    ),
    "dt underflows": (
        lambda a, c: _simulate(a, c, dt=5e-324),
        ftc.SettingError,
        r"ratio inf",
    ),
    "load_robot of an int": (
        lambda a, c: ftc.load_robot(5),
        ftc.SettingError,
        "load_robot takes a robot name, the path of a URDF file, a "
        "pin.Model or a pin.RobotWrapper; got int 5",
    ),
    "load_robot of bytes": (
        lambda a, c: ftc.load_robot(b"paper_2dof"),
        ftc.SettingError,
        "got bytes",
    ),
    "max_nv text": (
        lambda a, c: ftc.load_robot("paper_2dof", max_nv="ab"),
        ftc.SettingError,
        "max_nv must be an integer >= 1",
    ),
    "package_dirs int": (
        lambda a, c: ftc.load_robot("paper_2dof", package_dirs=5),
        ftc.SettingError,
        "package_dirs must be a folder",
    ),
    "q_locked text": (
        lambda a, c: ftc.load_robot(
            "paper_2dof", locked_joints=["joint1"], q_locked="ab"
        ),
        ftc.ShapeError,
        "q_locked must be numbers",
    ),
    "viscous friction overflows": (
        lambda a, c: ftc.load_robot("paper_2dof", viscous_friction=1e308),
        ftc.ModelError,
        r"viscous_friction must lie in \[0, 1e\+09\] \[N m s/rad\]",
    ),
    "armature overflows": (
        lambda a, c: ftc.load_robot("paper_2dof", armature=1e308),
        ftc.ModelError,
        r"armature must lie in \[0, 1e\+09\] \[kg m\^2\]",
    ),
    "mass matrix of text": (
        lambda a, c: a.mass_matrix("ab"),
        ftc.SettingError,
        "q must be numbers",
    ),
    "quintic duration text": (
        lambda a, c: Quintic(a, [0, 0], [1, 1], duration="ab"),
        ftc.TrajectoryError,
        "duration must be a finite number > 0",
    ),
    "quintic end overflows": (
        lambda a, c: Quintic(a, [0, 0], [1, 1], duration=1e308, t_start=1e308),
        ftc.TrajectoryError,
        "t_start and t_start \\+ duration must be finite",
    ),
    "sinusoid amplitude text": (
        lambda a, c: Sinusoid(a, "ab", 1.0),
        ftc.TrajectoryError,
        "amplitude must be numbers",
    ),
    "paper trajectory amplitude text": (
        lambda a, c: PaperTrajectory(amplitude="ab"),
        ftc.TrajectoryError,
        "amplitude must be numbers",
    ),
    "paper trajectory c negative": (
        lambda a, c: PaperTrajectory(c=-1.0),
        ftc.TrajectoryError,
        "c must be a finite number >= 0",
    ),
    "settling tolerance text": (
        lambda a, c: ftc.metrics.settling_time(_simulate(a, c), tol="ab"),
        ftc.SettingError,
        "tol must be a finite number > 0",
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_bad_value_is_a_typed_error_naming_it(case, arm, ctrl):
    call, error, match = CASES[case]
    with pytest.raises(error, match=match):
        call(arm, ctrl)


def test_a_urdf_damping_above_the_bound_is_refused(tmp_path):
    from tests.unit._urdf import arm_urdf

    path = tmp_path / "arm.urdf"
    path.write_text(arm_urdf(damping="1e308"))
    with pytest.raises(
        ftc.ModelError,
        match=r"joint 'shoulder' has <dynamics damping=1e\+308>; it must lie "
        r"in \[0, 1e\+09\] N m s/rad",
    ):
        ftc.load_robot(path)
