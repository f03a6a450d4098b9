"""One place decides: the engine where it knows every part, else NumPy."""

from __future__ import annotations

import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import engine
from finite_time_ctrl.actuators import TorqueDelay
from finite_time_ctrl.disturbances import TorqueDisturbance
from finite_time_ctrl.paper import Q0
from finite_time_ctrl.sensors import Noise
from finite_time_ctrl.trajectories import PaperTrajectory


@pytest.fixture
def arm():
    return ftc.load_robot("paper_2dof")


def run(plant, ctrl, **kw):
    return ftc.simulate(
        plant, ctrl, PaperTrajectory(), Q0, t_final=0.05, dt=1e-3, **kw
    )


class EulerPlant:
    """A user's own plant: semi-implicit Euler on the robot's dynamics."""

    def __init__(self, robot):
        self.robot, self.nq, self.nv = robot, robot.nq, robot.nv

    def step(self, q, v, tau, dt):
        v = v + dt * self.robot.forward_dynamics(q, v, tau)
        return q + dt * v, v


def test_built_in_parts_run_on_the_engine(arm):
    ctrl = ftc.FIDC(arm, Kp=50, Kd=25, a1=0.5)
    assert run(arm, ctrl).engine == "cpp"
    assert run(ftc.PinocchioPlant(arm, substeps=3), ctrl).engine == "cpp"
    for method in ("rk4", "midpoint", "euler"):
        assert run(arm, ctrl, integrator=method).engine == "cpp"
    assert run(arm, ctrl).settings["engine"] == "cpp"


def test_anything_else_runs_on_numpy(arm):
    ctrl = ftc.FIDC(arm, Kp=50, Kd=25, a1=0.5)
    noisy = run(arm, ctrl, sensor=Noise(arm, q_noise=1e-4))
    assert noisy.engine == "numpy"
    assert noisy.settings["engine_reason"] == (
        "the sensor Noise has no twin in the engine"
    )
    late = run(arm, ctrl, actuator=TorqueDelay(arm, 2))
    assert late.settings["engine_reason"].startswith("the actuator TorqueDe")
    pushed = run(arm, ctrl, disturbance=TorqueDisturbance(arm, "step", 1.0))
    assert pushed.engine == "numpy"
    assert run(EulerPlant(arm), ctrl).engine == "numpy"

    class Heun(ftc.integrators.Midpoint):  # another integrator: no twin
        pass

    assert run(arm, ctrl, integrator=Heun()).engine == "numpy"

    class MyFIDC(ftc.FIDC):  # may override the law: not the C++ twin's
        pass

    mine = run(arm, MyFIDC(arm, Kp=50, Kd=25, a1=0.5))
    assert mine.settings["engine_reason"] == (
        "MyFIDC has no C++ twin in the engine"
    )


def test_the_engine_knows_laws_and_integrators_by_name():
    """One table both sides read: each built-in law's engine_name is in
    the engine's table, with the very gains the class declares."""
    laws = engine.core().law_table()
    for name, cls in ftc.registry.of("law").classes().items():
        twin = cls.__dict__.get("engine_name")
        if twin is not None:
            assert set(laws[twin]) == set(cls.gain_names), name
    assert engine.core().integrator_names() == ["rk4", "midpoint", "euler"]
    for cls in (
        ftc.integrators.RK4,
        ftc.integrators.Midpoint,
        ftc.integrators.SemiImplicitEuler,
    ):
        assert cls.name in engine.core().integrator_names()


def test_a_missing_gain_is_named_by_the_engine(arm):
    dyn = engine.dynamics(arm)
    import numpy as np

    with pytest.raises(ValueError, match="reads the gain 'a2'"):
        engine.core().Law(
            dyn, "fidc", {n: np.ones(2) for n in ("Kp", "Kd", "a1")}
        )
    with pytest.raises(ValueError, match="no law named 'lqr'"):
        engine.core().Law(dyn, "lqr", {})


def test_numpy_can_be_forced(arm, monkeypatch):
    ctrl = ftc.IDC(arm, Kp=50, Kd=25)
    assert run(arm, ctrl, engine="numpy").engine == "numpy"
    monkeypatch.setenv("FTC_ENGINE", "numpy")
    assert run(arm, ctrl).engine == "numpy"
    assert run(arm, ctrl, engine="cpp").engine == "numpy"


def test_requiring_the_engine_says_why_it_cannot(arm):
    ctrl = ftc.IDC(arm, Kp=50, Kd=25)
    with pytest.raises(ftc.SettingError, match="EulerPlant, not a Pinoc"):
        run(EulerPlant(arm), ctrl, engine="cpp")
    with pytest.raises(ftc.SettingError, match="engine must be one of"):
        run(arm, ctrl, engine="fortran")


def test_a_bad_ftc_engine_value_is_named(arm, monkeypatch):
    monkeypatch.setenv("FTC_ENGINE", "fast")
    with pytest.raises(ftc.SettingError, match="FTC_ENGINE='fast'"):
        run(arm, ftc.IDC(arm, Kp=50, Kd=25))


def test_without_the_engine_the_library_says_so_once(arm, monkeypatch):
    monkeypatch.setattr(
        engine, "_state", {"core": None, "reason": "no compiler here"}
    )
    ctrl = ftc.IDC(arm, Kp=50, Kd=25)
    with pytest.warns(ftc.exceptions.EngineUnavailableWarning) as record:
        first = run(arm, ctrl)
        second = run(arm, ctrl)
    assert len(record) == 1 and "no compiler here" in str(record[0].message)
    assert first.engine == second.engine == "numpy" and second.success
    with pytest.raises(ftc.SettingError, match="no compiler here"):
        run(arm, ctrl, engine="cpp")


def test_an_engine_built_for_another_pin_is_refused(monkeypatch):
    import pinocchio

    monkeypatch.setattr(pinocchio, "__version__", "0.0.1")
    core, reason = engine._load()
    assert core is None
    assert "built against pin" in reason and "pin 0.0.1 is installed" in reason


def test_the_paper_runs_on_the_engine():
    """CI runs this: the engine was built and is the one that ran."""
    rollouts = ftc.paper.paper_rollouts(t_final=0.1)
    assert {r.engine for r in rollouts.values()} == {"cpp"}


def test_a_wheel_built_without_the_engine_says_why(monkeypatch):
    import sys
    import types

    info = types.SimpleNamespace(
        BUILT=False,
        REASON="it was not built: no C++ compiler was found",
        PINOCCHIO_VERSION="4.1.0",
    )
    monkeypatch.setitem(
        sys.modules, "finite_time_ctrl.engine._build_info", info
    )
    core, reason = engine._load()
    assert core is None and reason == info.REASON
