"""ControlLoop steps the loop simulate runs, one period per call.

A ControlLoop is driven here the way a user's 1 kHz loop drives it: a
PinocchioPlant stepped by hand (the plant simulate steps) gives the state
at t_k, ``step(t_k, q, v)`` gives the torque, held over the period. That
must be simulate's rollout of the same pipeline with ``saturate=True``:

- on NumPy the same :meth:`Pipeline.control` runs on the same (1, n) rows
  and the reference is sampled on the same grid, so torques and states are
  the same bits (``assert_array_equal``);
- on the engine the same member twins run (src/engine/member.cpp), while
  the hand-stepped plant is the NumPy PinocchioPlant where simulate steps
  the engine's twin of it: per docs/performance.md those agree bit for bit
  where the same operations run, and otherwise to the per-call contract
  of 1e-12 relative, which a contracting loop keeps and a finite-time law
  amplifies (see ENGINE_RTOL).

Replaying a NumPy rollout's recorded states through the engine's loop
checks the per-call contract without any closed loop in between.
"""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import sensors
from finite_time_ctrl.control_loop import REFERENCE_ROWS
from finite_time_ctrl.engine import available
from finite_time_ctrl.exceptions import SettingError, ShapeError
from finite_time_ctrl.paper import Q0
from finite_time_ctrl.plants import PinocchioPlant
from finite_time_ctrl.trajectories import PaperTrajectory, Sinusoid

DT = 1e-3  # [s]
T_FINAL = 0.4  # [s]: 400 periods, through the transient
#: The engine's loop against the engine's rollout, closed through the
#: NumPy plant where simulate steps the engine's plant: per-call
#: differences of an ulp (docs/performance.md: 1e-12 relative per call)
#: over 400 periods. Measured: 0.0 (the same bits) for every pipeline
#: here; the allowance is the contract's per-call bound, times the
#: periods for a finite-time law's growth (not Lipschitz at zero error).
ENGINE_RTOL = 1e-12 * 400
#: Per call, replaying recorded states: docs/performance.md's contract.
CALL_RTOL = 1e-12

needs_engine = pytest.mark.skipif(
    not available(), reason="the compiled engine is not built here"
)


@pytest.fixture(scope="module")
def robot():
    return ftc.load_robot("paper_2dof")


def pipelines(robot):
    """The pipelines compared: stateless, stateful laws, a delayed sensor."""
    fidc = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    return {
        "fidc": ftc.Pipeline(fidc),
        "pid": ftc.Pipeline(ftc.PID(robot, Kp=50.0, Ki=100.0, Kd=25.0)),
        "sampled_fidc": ftc.Pipeline(
            ftc.SampledFIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
        ),
        "delayed": ftc.Pipeline(
            fidc, sensor=sensors.MeasurementDelay(robot, 2)
        ),
        "noisy": ftc.Pipeline(
            ftc.IDC(robot, Kp=50.0, Kd=25.0),
            sensor=sensors.Noise(robot, q_noise=1e-4, v_noise=1e-3, seed=3),
        ),
        "encoders": ftc.Pipeline(
            ftc.IDC(robot, Kp=50.0, Kd=25.0),
            sensor=[
                sensors.PositionsOnly(robot),
                sensors.VelocityFromPositions(robot, cutoff=200.0),
            ],
        ),
        # Positions alone, through the law's own observer.
        "ofidc": ftc.Pipeline(
            ftc.OutputFeedbackFIDC(robot, Kp=50.0, Kd=25.0),
            sensor=sensors.PositionsOnly(robot),
        ),
    }


NAMES = (
    "fidc",
    "pid",
    "sampled_fidc",
    "delayed",
    "noisy",
    "encoders",
    "ofidc",
)
#: The pipelines whose sensors or estimator make the velocity.
NO_V = {"encoders", "ofidc"}


def drive(loop, plant, q0, n_steps, give_v=True):
    """Run ``loop`` against ``plant`` stepped by hand; return (Q, V, TAU)."""
    q, v = np.array(q0, float)[None], np.zeros((1, plant.nv))
    Q, V, TAU = [], [], []
    for k in range(n_steps + 1):
        tau = loop.step(k * DT, q[0], v[0] if give_v else None)
        Q.append(q[0].copy())
        V.append(v[0].copy())
        TAU.append(tau.copy())
        if k < n_steps:
            q, v = plant.step(q, v, tau[None], DT)
    return np.array(Q), np.array(V), np.array(TAU)


def rollout_of(robot, pipeline, engine):
    plant = PinocchioPlant(robot)
    r = ftc.simulate(
        plant,
        pipeline,
        PaperTrajectory(),
        Q0,
        t_final=T_FINAL,
        dt=DT,
        saturate=True,
        engine=engine,
    )
    assert r.engine == engine
    return plant, r


@pytest.mark.parametrize("name", NAMES)
def test_numpy_loop_is_simulate_bit_for_bit(robot, name):
    pipeline = pipelines(robot)[name]
    plant, r = rollout_of(robot, pipeline, "numpy")
    loop = ftc.ControlLoop(pipeline, PaperTrajectory(), dt=DT, engine="numpy")
    assert loop.engine == "numpy"
    Q, V, TAU = drive(loop, plant, Q0, len(r.t) - 1, name not in NO_V)
    np.testing.assert_array_equal(TAU, r.tau)
    np.testing.assert_array_equal(Q, r.q)
    np.testing.assert_array_equal(V, r.v)
    np.testing.assert_array_equal(loop.last_reference.q, r.q_d[-1])


def close(a, b, rtol):
    scale = max(1.0, float(np.max(np.abs(b))))
    return float(np.max(np.abs(a - b))) <= rtol * scale


@needs_engine
@pytest.mark.parametrize("name", NAMES)
def test_engine_loop_is_the_engine_rollout(robot, name):
    pipeline = pipelines(robot)[name]
    plant, r = rollout_of(robot, pipeline, "cpp")
    loop = ftc.ControlLoop(pipeline, PaperTrajectory(), dt=DT, engine="cpp")
    assert loop.engine == "cpp" and loop.engine_reason is None
    Q, V, TAU = drive(loop, plant, Q0, len(r.t) - 1, name not in NO_V)
    assert close(TAU, r.tau, ENGINE_RTOL), np.max(np.abs(TAU - r.tau))
    assert close(Q, r.q, ENGINE_RTOL), np.max(np.abs(Q - r.q))


@needs_engine
@pytest.mark.parametrize("name", NAMES)
def test_engine_loop_replays_numpy_torques_per_call(robot, name):
    """The NumPy rollout's states in, its torques out, call by call."""
    pipeline = pipelines(robot)[name]
    _, r = rollout_of(robot, pipeline, "numpy")
    loop = ftc.ControlLoop(pipeline, PaperTrajectory(), dt=DT, engine="cpp")
    for k in range(len(r.t)):
        v = None if name in NO_V else r.v[k]
        tau = loop.step(r.t[k], r.q[k], v)
        assert close(tau, r.tau[k], CALL_RTOL), (k, tau, r.tau[k])


@needs_engine
def test_a_wrong_gain_is_seen(robot):
    """The replay would catch a law that is not the rollout's."""
    _, r = rollout_of(robot, pipelines(robot)["pid"], "numpy")
    other = ftc.PID(robot, Kp=50.0, Ki=100.0 * (1 + 1e-6), Kd=25.0)
    loop = ftc.ControlLoop(other, PaperTrajectory(), dt=DT, engine="cpp")
    worst = max(
        float(np.max(np.abs(loop.step(r.t[k], r.q[k], r.v[k]) - r.tau[k])))
        for k in range(len(r.t))
    )
    assert worst > 1e3 * CALL_RTOL * float(np.max(np.abs(r.tau)))


@pytest.mark.parametrize("engine", ["numpy", "cpp"])
def test_reset_starts_the_state_again(robot, engine):
    if engine == "cpp" and not available():
        pytest.skip("the compiled engine is not built here")
    pid = ftc.PID(robot, Kp=50.0, Ki=100.0, Kd=25.0)
    loop = ftc.ControlLoop(pid, PaperTrajectory(), dt=DT, engine=engine)
    q, v = np.array(Q0), np.zeros(2)
    first = [loop.step(k * DT, q, v).copy() for k in range(20)]
    # The integral has moved the torque: without reset the next calls
    # would differ from the first ones.
    assert not np.array_equal(first[0], first[-1])
    loop.reset()
    again = [loop.step(k * DT, q, v).copy() for k in range(20)]
    np.testing.assert_array_equal(np.array(again), np.array(first))


@pytest.mark.parametrize("engine", ["numpy", "cpp"])
def test_skipped_instants_are_counted(robot, engine):
    if engine == "cpp" and not available():
        pytest.skip("the compiled engine is not built here")
    loop = ftc.ControlLoop(robot, PaperTrajectory(), dt=DT, engine=engine)
    q, v = np.array(Q0), np.zeros(2)
    loop.step(0.0, q, v)
    loop.step(1.0004e-3, q, v)  # instant 1 (within half a period)
    loop.step(4e-3, q, v)  # instant 4: 2 and 3 were missed
    assert loop.missed == 2
    assert loop.last_time == pytest.approx(4e-3, abs=0)
    np.testing.assert_array_equal(
        loop.last_reference.q, PaperTrajectory().sample([4 * DT]).q[0]
    )


def call_peaks(fn, args):
    """Return the traced memory each ``fn(*a)`` made at its peak [bytes].

    Measured against the same reading around a call, with the same
    arguments, of a function that makes nothing, so that what
    tracemalloc's own readings allocate cancels out. The first WARM_UP
    calls of each are made under tracing but not kept: tracemalloc's
    own tables settle over them (measured: +64 bytes over the first 17
    calls of the engine's step, then the steady value).
    """

    def nothing(t, q, v):
        return None

    out = {}
    tracemalloc.start()
    try:
        for name, f in (("nothing", nothing), ("fn", fn)):
            peaks = []
            for a in args:
                tracemalloc.reset_peak()
                before = tracemalloc.get_traced_memory()[0]
                f(*a)
                peaks.append(tracemalloc.get_traced_memory()[1] - before)
            out[name] = np.array(peaks[WARM_UP:])
    finally:
        tracemalloc.stop()
    return out["fn"] - out["nothing"]


WARM_UP = 100  # calls
#: What a step may leave in the measure above [bytes]: less than the
#: smallest Python object (a float is 24 bytes, an int 28) and than one
#: NumPy view (measured +32 to +64 bytes here). Measured for the engine's
#: step: +8 (not an object: the allocator's bookkeeping of the C call).
NOTHING_MADE = 16


@needs_engine
def test_the_engine_step_allocates_nothing(robot):
    """A step on the engine makes no Python object and no NumPy array.

    tracemalloc traces every allocation of a Python object and of NumPy
    data. Over 1000 calls (after WARM_UP), each call's peak of traced
    memory over that of a call that makes nothing must stay below
    NOTHING_MADE: a result array, a view, a temporary, or a Python int or
    float of the instant would each exceed it. The exception, by design,
    is the call in REFERENCE_ROWS that samples the next rows of the
    reference (in NumPy): those calls are set apart, and must be the only
    ones that allocate. Two controls show the measure sees an allocation:
    a function that makes one view of q, and the NumPy path. The result
    is the loop's one buffer, every call.
    """
    pipeline = pipelines(robot)["delayed"]
    q, v = np.array(Q0), np.zeros(2)
    ks = np.arange(1, WARM_UP + 1001)
    times = [(k * DT, q, v) for k in ks]
    samples = ks[WARM_UP:] % REFERENCE_ROWS == 0  # the calls that sample
    extra = {}
    for engine in ("cpp", "numpy"):
        loop = ftc.ControlLoop(
            pipeline, PaperTrajectory(), dt=DT, engine=engine
        )
        out = loop.step(0.0, q, v)  # samples the reference
        extra[engine] = call_peaks(loop.step, times)
        assert loop.step((WARM_UP + 1001) * DT, q, v) is out
    extra["view"] = call_peaks(lambda t, q, v: q[None], times)
    cpp = extra["cpp"]
    assert cpp[~samples].max() < NOTHING_MADE, np.unique(cpp[~samples])
    assert np.all(cpp[samples] > 1000)  # sampling allocates, and is seen
    assert np.median(extra["view"]) >= NOTHING_MADE, extra["view"]
    assert extra["numpy"].min() > 1000, extra["numpy"].min()


def test_the_result_is_the_loops_buffer(robot):
    """Both paths return the one array they overwrite (copy to keep)."""
    for engine in ("cpp", "numpy") if available() else ("numpy",):
        loop = ftc.ControlLoop(robot, PaperTrajectory(), dt=DT, engine=engine)
        q, v = np.array(Q0), np.zeros(2)
        first = loop.step(0.0, q, v)
        kept = first.copy()
        second = loop.step(DT, q + 0.1, v)
        assert second is first
        assert not np.array_equal(second, kept)


# Bad inputs: typed errors that name the culprit, on both paths.


@pytest.fixture(params=["numpy", "cpp"])
def loop(request, robot):
    if request.param == "cpp" and not available():
        pytest.skip("the compiled engine is not built here")
    return ftc.ControlLoop(
        ftc.PID(robot, Kp=50.0, Ki=100.0, Kd=25.0),
        PaperTrajectory(),
        dt=DT,
        engine=request.param,
    )


def test_wrong_shapes_are_named(loop):
    with pytest.raises(ShapeError, match=r"q has shape \(3,\) .* nq=2"):
        loop.step(0.0, np.zeros(3), np.zeros(2))
    with pytest.raises(ShapeError, match=r"v has shape \(1, 2\) .* nv=2"):
        loop.step(0.0, np.zeros(2), np.zeros((1, 2)))


def test_non_finite_states_are_named(loop):
    with pytest.raises(SettingError, match=r"q must be finite; q\[1\] = nan"):
        loop.step(0.0, np.array([0.0, np.nan]), np.zeros(2))
    with pytest.raises(SettingError, match=r"v must be finite; v\[0\] = inf"):
        loop.step(0.0, np.zeros(2), np.array([np.inf, 0.0]))


def test_time_must_advance(loop):
    q, v = np.array(Q0), np.zeros(2)
    loop.step(0.010, q, v)
    for t in (0.010, 0.0104, 0.005):
        with pytest.raises(SettingError, match="not after the last call"):
            loop.step(t, q, v)
    with pytest.raises(SettingError, match="t must be finite"):
        loop.step(float("nan"), q, v)
    with pytest.raises(SettingError, match="t must be a real number"):
        loop.step("0.02", q, v)


def test_a_refused_call_changes_nothing(loop, robot):
    """After refused calls, the loop steps as if they were never made."""
    q, v = np.array(Q0), np.zeros(2)
    fresh = ftc.ControlLoop(
        loop.pipeline,
        PaperTrajectory(),
        dt=DT,
        saturate=False,
        engine=loop.engine,
    )
    for k in range(5):
        with pytest.raises(SettingError):
            loop.step(k * DT, np.array([np.nan, 0.0]), v)
        with pytest.raises(ShapeError):
            loop.step(k * DT, q, np.zeros(3))
        np.testing.assert_array_equal(
            loop.step(k * DT, q, v), fresh.step(k * DT, q, v)
        )


def test_other_arrays_are_converted(loop):
    """Lists and float32 take the converting path to the same torque."""
    q, v = np.array(Q0), np.zeros(2)
    twin = ftc.ControlLoop(
        loop.pipeline,
        PaperTrajectory(),
        dt=DT,
        saturate=False,
        engine=loop.engine,
    )
    expected = twin.step(0.0, q, v).copy()
    got = loop.step(0.0, list(Q0), np.zeros(2, np.float32))
    np.testing.assert_array_equal(got, expected)


def test_v_none_needs_sensors_that_make_it(loop):
    with pytest.raises(SettingError, match="v=None, but the pipeline"):
        loop.step(0.0, np.array(Q0))


def test_settings_are_checked(robot):
    fidc = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    with pytest.raises(SettingError, match="dt"):
        ftc.ControlLoop(fidc, PaperTrajectory(), dt=0.0)
    with pytest.raises(TypeError, match="trajectory must be"):
        ftc.ControlLoop(fidc, lambda t: t, dt=DT)
    three = ftc.load_robot("ur5")
    with pytest.raises(ShapeError, match="the trajectory has nq=6"):
        ftc.ControlLoop(
            fidc, Sinusoid(three, amplitude=0.1, frequency=1.0), dt=DT
        )
    with pytest.raises(TypeError, match="saturate must be"):
        ftc.ControlLoop(fidc, PaperTrajectory(), dt=DT, saturate="yes")
    with pytest.raises(SettingError, match="given beside a Pipeline"):
        ftc.ControlLoop(
            ftc.Pipeline(fidc),
            PaperTrajectory(),
            dt=DT,
            sensor=sensors.PositionsOnly(robot),
        )


@needs_engine
def test_engine_cpp_says_why_it_cannot(robot):
    """A subclass of an observer, which may change it, has no twin: "cpp"
    refuses naming it, "auto" runs it on NumPy."""

    class MyObserver(ftc.estimators.HomogeneousObserver):
        pass

    law = ftc.OutputFeedbackFIDC(robot, Kp=50.0, Kd=25.0)
    positions = sensors.PositionsOnly(robot)
    mine = MyObserver(robot)
    with pytest.raises(SettingError, match="engine='cpp' cannot run this"):
        ftc.ControlLoop(
            law,
            PaperTrajectory(),
            dt=DT,
            sensor=positions,
            estimator=mine,
            engine="cpp",
        )
    auto = ftc.ControlLoop(
        law, PaperTrajectory(), dt=DT, sensor=positions, estimator=mine
    )
    assert auto.engine == "numpy" and "MyObserver" in auto.engine_reason
    assert auto.step(0.0, np.array(Q0)).shape == (2,)  # it needs no v


def test_a_pipelines_own_saturation_stays(robot):
    own = ftc.actuators.Saturation(robot, limit=5.0)
    pipeline = ftc.Pipeline(ftc.IDC(robot, Kp=50.0, Kd=25.0), actuator=own)
    assert ftc.ControlLoop(pipeline, PaperTrajectory(), dt=DT).pipeline is (
        pipeline
    )
    other = ftc.actuators.Saturation(robot, limit=7.0)
    loop = ftc.ControlLoop(pipeline, PaperTrajectory(), dt=DT, saturate=other)
    assert loop.pipeline.saturation is other
    loop = ftc.ControlLoop(pipeline, PaperTrajectory(), dt=DT, saturate=False)
    assert loop.pipeline.saturation is own


def test_a_robot_gets_fidc_with_the_papers_gains(robot):
    loop = ftc.ControlLoop(robot, PaperTrajectory(), dt=DT)
    assert isinstance(loop.pipeline.law, ftc.FIDC)
    assert loop.pipeline.law.gains["a1"] == ftc.FIDC.default_gains["a1"]
    assert loop.pipeline.saturation is not None
    assert "ControlLoop(Pipeline(FIDC" in repr(loop)
