"""One place decides: the engine where it knows every part, else NumPy."""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import actuators, disturbances, engine, sensors
from finite_time_ctrl.actuators import TorqueDelay
from finite_time_ctrl.disturbances import TorqueDisturbance
from finite_time_ctrl.estimators import HomogeneousObserver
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


def test_every_built_in_stage_runs_on_the_engine(arm):
    ctrl = ftc.FIDC(arm, Kp=50, Kd=25, a1=0.5)
    cases = [
        dict(sensor=Noise(arm, q_noise=1e-4)),
        dict(
            sensor=[
                sensors.Encoders(arm, 4096, noise=1e-5, offset=0.01),
                sensors.VelocityFromPositions(arm, 50.0),
            ]
        ),
        dict(sensor=sensors.MeasurementDelay(arm, 2)),
        dict(
            actuator=[TorqueDelay(arm, 2), actuators.TorqueRateLimit(arm, 1e3)]
        ),
        dict(disturbance=[TorqueDisturbance(arm, "step", 1.0)] * 2),
        dict(saturate=True),
    ]
    for kw in cases:
        ro = run(arm, ctrl, **kw)
        assert ro.engine == "cpp", (kw, ro.settings["engine_reason"])
    for law in (
        ftc.SampledFIDC(arm, Kp=50, Kd=25, a1=0.5),
        ftc.ImplicitCTSM(arm, **ftc.CTSM.default_gains),
        ftc.controllers.SampledDampingCompensation(ctrl),
    ):
        assert run(arm, law).engine == "cpp", type(law).__name__
    damped = ftc.load_robot("paper_2dof")
    damped.damping = [500.0, 500.0]  # [N m s/rad]: stiff
    plant = ftc.PinocchioPlant(damped)
    assert plant.steps_exponentially(1e-3)
    ro = run(plant, ftc.FIDC(damped, Kp=50, Kd=25, a1=0.5))
    assert ro.engine == "cpp"
    assert ro.settings["plant"]["dissipation"]["exponential"]


class MyNoise(Noise):
    """A subclass may change the stage: it does not inherit the twin."""


class Hum(disturbances.Disturbance):
    """A user's own disturbance: a 50 Hz hum on every joint."""

    def torque(self, q, v, state, *, t, dt):
        return np.full(q.shape, np.sin(100 * np.pi * t)), state


class DeadBand(actuators.Actuator):
    """A user's own actuator: torques below 0.1 N m are lost."""

    def apply(self, tau, state, *, t, dt):
        return np.where(np.abs(tau) < 0.1, 0.0, tau), state


class MyFIDC(ftc.FIDC):
    """A subclass may override the law: it is not the C++ twin's."""


def test_anything_else_runs_on_numpy(arm):
    ctrl = ftc.FIDC(arm, Kp=50, Kd=25, a1=0.5)
    mine = run(arm, ctrl, sensor=[Noise(arm, 1e-4), MyNoise(arm, 1e-4)])
    assert mine.engine == "numpy"
    assert mine.settings["engine_reason"] == (
        "the sensor MyNoise has no twin in the engine"
    )
    hum = run(
        arm, ctrl, disturbance=[TorqueDisturbance(arm, "step", 1.0), Hum(arm)]
    )
    assert hum.settings["engine_reason"] == (
        "the disturbance Hum has no twin in the engine"
    )
    dead = run(arm, ctrl, actuator=[TorqueDelay(arm, 1), DeadBand(arm)])
    assert dead.settings["engine_reason"] == (
        "the actuator DeadBand has no twin in the engine"
    )

    class Chain(sensors.SensorChain):  # a chain with a step of its own
        def measure(self, q, v, state, *, t, dt):
            return super().measure(q, v, state, t=t, dt=dt)

    chained = run(arm, ctrl, sensor=Chain([Noise(arm, 1e-4)]))
    assert chained.settings["engine_reason"] == (
        "the sensor Chain has no twin in the engine"
    )
    assert run(EulerPlant(arm), ctrl).engine == "numpy"

    class Heun(ftc.integrators.Midpoint):  # another integrator: no twin
        pass

    assert run(arm, ctrl, integrator=Heun()).engine == "numpy"
    mine = run(arm, MyFIDC(arm, Kp=50, Kd=25, a1=0.5))
    assert mine.settings["engine_reason"] == (
        "MyFIDC has no C++ twin in the engine"
    )
    wrapped = run(
        arm,
        ftc.controllers.SampledDampingCompensation(
            MyFIDC(arm, Kp=50, Kd=25, a1=0.5)
        ),
    )
    assert wrapped.settings["engine_reason"] == (
        "MyFIDC has no C++ twin in the engine"
    )


def test_the_engine_knows_stages_by_name(arm):
    """One table both sides read: every built-in stage class declares a
    twin the engine has, and every parameter the twin reads is an
    attribute of the stage, of the kind the table says."""
    table = engine.core().stage_table()
    built = {
        "sensor": [
            sensors.Quantization(arm, 4096),
            Noise(arm, 1e-4),
            sensors.Offset(arm, 0.1),
            sensors.PositionsOnly(arm),
            sensors.VelocityFromPositions(arm, 30.0),
            sensors.MeasurementDelay(arm, 2),
        ],
        "actuator": [
            TorqueDelay(arm, 2),
            actuators.TorqueRateLimit(arm, 1e3),
            actuators.Saturation(arm),
        ],
        "disturbance": [
            TorqueDisturbance(arm, kind, 1.0) for kind in disturbances.KINDS
        ],
        "estimator": [HomogeneousObserver(arm)],
    }
    assert set(built) == set(table)
    for kind, stages in built.items():
        assert {type(s).engine_name for s in stages} == set(table[kind])
        for s in stages:
            entry = table[kind][type(s).__dict__["engine_name"]]
            given = engine.parameters(s, entry["parameters"], arm.nv, dt=1e-3)
            for name, what, optional in entry["parameters"]:
                if name not in given:
                    assert optional and getattr(s, name) is None, (s, name)
                elif what == "joint":
                    assert given[name].shape == (arm.nv,)
                elif what == "scalar":
                    assert given[name].shape == (1,)
    # Chains are opened into their stages, not twinned.
    for chain in (sensors.SensorChain, sensors.Encoders):
        assert chain.__dict__.get("engine_name") is None


def test_the_engine_knows_laws_and_integrators_by_name(arm):
    """One table both sides read: each built-in law's engine_name is in
    the engine's table, whose gains are the very gains the class
    declares; those of a law's own observer (OutputFeedbackFIDC's omega
    and rho) are its estimator twin's to read."""
    laws = engine.core().law_table()
    estimators = engine.core().stage_table()["estimator"]
    named = {ftc.controllers.SampledDampingCompensation.engine_name}
    for name, cls in ftc.registry.of("law").classes().items():
        twin = cls.__dict__.get("engine_name")
        if twin is None:
            continue
        named.add(twin)
        gains = {
            p for p, kind, _ in laws[twin]["parameters"] if kind == "joint"
        }
        rest = set(cls.gain_names) - gains
        if rest:
            law = cls(arm, **cls.default_gains_for(arm, arm.neutral()))
            observer = law.default_estimator()
            assert type(observer).__dict__["engine_name"] in estimators
            assert rest <= set(observer.parameter_names), name
        assert gains <= set(cls.gain_names), name
    assert named == set(laws)
    assert laws["sampled_damping"]["parameters"] == [("inner", "law", False)]
    assert engine.core().integrator_names() == [
        "rk4",
        "midpoint",
        "euler",
        "exponential_rk4",
    ]
    for cls in (
        ftc.integrators.RK4,
        ftc.integrators.Midpoint,
        ftc.integrators.SemiImplicitEuler,
    ):
        assert cls.name in engine.core().integrator_names()


def test_a_missing_gain_is_named_by_the_engine(arm):
    dyn = engine.dynamics(arm)
    with pytest.raises(ValueError, match="reads the parameter 'a2'"):
        engine.core().Law(
            dyn, "fidc", {n: np.ones(2) for n in ("Kp", "Kd", "a1")}
        )
    with pytest.raises(ValueError, match="no law named 'lqr'"):
        engine.core().Law(dyn, "lqr", {})
    with pytest.raises(ValueError, match=r"'Kp' must have shape \(nv,\)"):
        engine.core().Law(dyn, "idc", {"Kp": np.ones(3), "Kd": np.ones(2)})
    with pytest.raises(ValueError, match="table does not list"):
        engine.core().Law(
            dyn, "idc", {"Kp": np.ones(2), "Kd": np.ones(2), "Ki": np.ones(2)}
        )
    with pytest.raises(ValueError, match="has no one-state call"):
        engine.core().Law(dyn, "sampled_fidc", {})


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
