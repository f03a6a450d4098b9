"""The homogeneous observer and output-feedback FIDC on the engine.

The NumPy stages are the readable reference
(:class:`~finite_time_ctrl.estimators.HomogeneousObserver`,
:class:`~finite_time_ctrl.OutputFeedbackFIDC`); their twins
(src/engine/estimators.cpp, the ``ofidc`` entry of src/engine/laws.cpp)
cite the same equations and run the same IEEE operations in the same
order: the prediction, the innovation through the robot's difference,
the explicit correction or the implicit one's bracketed Newton iterations
joint by joint, the corrections through the robot's integrate, the
nominal forward dynamics of the commanded torque. The correction's gains
are the Python stage's own (``correction_gains`` at the period), so the
one operation that differs in kind is ``pow``: libm's on the engine,
NumPy's on the NumPy path. The contract of docs/performance.md, as
tested here:

* **Bit for bit where the same operations run**: where NumPy's ``pow``
  is libm's for the exponents of the rollout (checked on the machine by
  :func:`numpy_pow_is_libm`), the rollouts are the same bits, through
  encoders, noise (the same draws on both paths), batches and failures.
* **Elsewhere** (NumPy's vectorised ``pow`` on AVX-512 machines differs
  from libm's by an ulp; the Panda's mimic finger makes its forward
  dynamics a Cholesky solve on the engine and an LU solve in NumPy),
  OFIDC is a finite-time loop, not Lipschitz at zero error: held to the
  loop's own sensitivity to a last-bit change of its start
  (:func:`~.test_stage_agreement.sensitivity`).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import actuators, disturbances, sensors
from finite_time_ctrl.controllers import SampledDampingCompensation
from finite_time_ctrl.estimators import HomogeneousObserver
from finite_time_ctrl.trajectories import PaperTrajectory, Sinusoid

from .test_stage_agreement import gap, identical, sensitivity

DT = 1e-3  # [s]


@functools.lru_cache(maxsize=None)
def _pow_is_libm(exponents: tuple) -> bool:
    return numpy_pow_is_libm(exponents)


def numpy_pow_is_libm(exponents) -> bool:
    """Whether NumPy's ``x ** a`` is libm's ``pow`` here, bit for bit.

    On 10^5 seeded values over the range of |e| / rho the observer and
    the law see (1e-12 to 1e4), for each exponent ``a`` as the NumPy
    stages pass it (a NumPy scalar, and a Python float for the law's
    exponents). ``math.pow`` is libm's.
    """
    x = 10.0 ** np.random.default_rng(0).uniform(-12.0, 4.0, 100_000)
    for a in exponents:
        libm = np.array([math.pow(xi, float(a)) for xi in x])
        for given in (np.float64(a), float(a)):
            if not np.array_equal(x**given, libm):
                return False
    return True


def exponents_of(law, observer) -> list[float]:
    """Every exponent a rollout of ``law`` with ``observer`` raises to."""
    out = [getattr(law, a) for a in ("a1", "a2") if hasattr(law, a)]
    for a in observer.exponents:
        out += [float(a), float(a) - 1.0]  # the Newton slope's too
    return out


def same_operations(robot, exponents) -> bool:
    """Whether both paths run the same operations on ``robot``.

    NumPy's ``pow`` must be libm's for the exponents, and the robot's
    forward dynamics the same calls: a mimic model with nv > 2 solves
    M a = b with Eigen's Cholesky on the engine and LAPACK's LU in NumPy
    (held per call to 1e-12 by test_agreement.py).
    """
    mimic_solve = robot.has_mimic and robot.nv > 2
    return not mimic_solve and _pow_is_libm(tuple(exponents))


def agree(plant, controller, trajectory, q0, **kw):
    """The engine's rollout is the NumPy one, per the contract above."""
    x, y = (
        ftc.simulate(plant, controller, trajectory, q0, engine=e, **kw)
        for e in ("cpp", "numpy")
    )
    pipeline = ftc.Pipeline(controller, estimator=kw.get("estimator"))
    law, observer = pipeline.law, pipeline.estimator
    if same_operations(law.robot, exponents_of(law, observer)):
        identical(x, y)
    else:
        assert x.engine == "cpp" and (x.status, x.message) == (
            y.status,
            y.message,
        )
        assert gap(x, y) <= sensitivity(
            plant, controller, trajectory, q0, y, **kw
        )
    return x, y


@pytest.fixture(scope="module")
def arms():
    return {
        "paper": ftc.load_robot("paper_2dof"),  # a mimic joint
        "ur5": ftc.load_robot("ur5"),
        "panda": ftc.load_robot("panda"),  # a mimic finger, nv = 8
        "continuous": ftc.load_robot("double_pendulum_continuous"),
    }


def ofidc(robot, **changes):
    return ftc.OutputFeedbackFIDC(
        robot, **{**ftc.OutputFeedbackFIDC.default_gains, **changes}
    )


def reference(robot):
    if robot.name == "paper_2dof":
        return PaperTrajectory()
    return Sinusoid(robot, amplitude=0.3, frequency=1.0)


def start(robot):
    """An error of 0.05 rad on every joint, at the reference's start."""
    return robot.integrate(reference(robot)(0.0).q, np.full(robot.nv, 0.05))


#: The sensors OFIDC reads positions from, noisy; seeded.
SENSORS = {
    "encoders": lambda r: sensors.Encoders(r, 4096, noise=1e-5, seed=2),
    "positions_only": lambda r: [
        sensors.Noise(r, 1e-4, seed=5),
        sensors.PositionsOnly(r),
    ],
}


@pytest.mark.parametrize("disturbance", [True, False])
@pytest.mark.parametrize("discretization", ["explicit", "implicit"])
@pytest.mark.parametrize("sensor", sorted(SENSORS))
@pytest.mark.parametrize("kind", ["paper", "ur5", "panda", "continuous"])
def test_ofidc_with_its_observer(
    arms, kind, sensor, discretization, disturbance
):
    robot = arms[kind]
    law = ofidc(robot, discretization=discretization, disturbance=disturbance)
    x, y = agree(
        robot,
        law,
        reference(robot),
        start(robot),
        t_final=0.3,
        dt=DT,
        sensor=SENSORS[sensor](robot),
        # A constant torque the disturbance channel estimates [N m]; the
        # Panda's last link (about 1e-3 kg m^2) loses track under 1 N m.
        disturbance=disturbances.TorqueDisturbance(
            robot, "constant", 1.0 if kind == "paper" else 0.05
        ),
    )
    assert x.success
    assert x.settings["pipeline"]["estimator"]["class"].endswith(
        "HomogeneousObserver"
    )


@pytest.mark.parametrize("degree", [-1.0 / 3.0, -0.25, 0.0])
@pytest.mark.parametrize("discretization", ["explicit", "implicit"])
def test_every_degree_from_levants_differentiator_to_linear(
    arms, degree, discretization
):
    """d = -1/3: the set-valued last injection (and the implicit
    correction's s = 0 within its jump); d = -1/4: a square root among
    the exponents; d = 0: the linear observer and IDC."""
    robot = arms["paper"]
    law = ofidc(robot, degree=degree, discretization=discretization)
    agree(
        robot,
        law,
        reference(robot),
        start(robot),
        t_final=0.3,
        dt=DT,
        sensor=SENSORS["encoders"](robot),
    )


def test_the_observer_before_another_law(arms):
    """FIDC and CFPD+ read the observer's estimates and cancel its w."""
    robot = arms["paper"]
    observer = HomogeneousObserver(robot, 30.0, degree=-0.2)
    for law in (
        ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.6),
        ftc.CFPDPlus(robot, Kp=50.0, Kd=25.0, a1=0.6),
        ftc.PID(robot, Kp=50.0, Ki=80.0, Kd=25.0),
    ):
        agree(
            robot,
            law,
            reference(robot),
            start(robot),
            t_final=0.2,
            dt=DT,
            sensor=SENSORS["encoders"](robot),
            estimator=observer,
        )


@pytest.mark.parametrize("damping", ["none", "mild"])
def test_the_damping_compensation_cancels_the_observers_w(damping):
    """SampledDampingCompensation(FIDC) at the observer's estimates: its
    wrapped law alone without dissipation (the same operations), its
    Taylor series in T A with mild damping (another evaluation of the same
    functions, test_stage_agreement.py: held to the loop's sensitivity)."""
    robot = ftc.load_robot("paper_2dof")
    if damping == "mild":
        robot.damping = [3.0, 2.0]  # [N m s/rad]
    law = SampledDampingCompensation(ftc.FIDC(robot, Kp=50, Kd=25, a1=0.6))
    observer = HomogeneousObserver(robot, 30.0, degree=-0.2)
    kw = dict(
        t_final=0.2,
        dt=DT,
        sensor=SENSORS["encoders"](robot),
        estimator=observer,
    )
    traj, q0 = reference(robot), start(robot)
    if damping == "none":
        agree(robot, law, traj, q0, **kw)
        return
    x, y = (
        ftc.simulate(robot, law, traj, q0, engine=e, **kw)
        for e in ("cpp", "numpy")
    )
    assert x.engine == "cpp" and (x.status, x.message) == (
        y.status,
        y.message,
    )
    assert gap(x, y) <= sensitivity(robot, law, traj, q0, y, **kw)


def test_a_batch_with_shared_and_own_stages(arms):
    """Members that share one observer and one Noise stage (the NumPy
    loop stacks their laws and shares the draws), members with their own,
    and members without an observer, in one batch."""
    robot = arms["paper"]
    first = ofidc(robot)
    shared = first.default_estimator()
    noise = sensors.Encoders(robot, 4096, noise=1e-5, seed=9)
    pipelines = [
        ftc.Pipeline(first, sensor=noise),
        ftc.Pipeline(ofidc(robot, Kp=16.0), sensor=noise, estimator=shared),
        ftc.Pipeline(ofidc(robot, discretization="implicit"), sensor=noise),
        ftc.Pipeline(
            ofidc(robot, disturbance=False),
            sensor=sensors.Encoders(robot, 4096, noise=1e-5, seed=4),
        ),
        ftc.Pipeline(
            ftc.IDC(robot, Kp=50.0, Kd=25.0),
            sensor=[noise, sensors.VelocityFromPositions(robot, 30.0)],
        ),
        ftc.Pipeline(first, sensor=sensors.PositionsOnly(robot)),
        # The observer is told the law's torque, not the delayed one, nor
        # the clipped one.
        ftc.Pipeline(
            first, sensor=noise, actuator=actuators.TorqueDelay(robot, 2)
        ),
        ftc.Pipeline(
            ofidc(robot, discretization="implicit"),
            sensor=noise,
            actuator=actuators.Saturation(robot, 3.0),  # [N m]
        ),
    ]
    n = len(pipelines)
    q0 = np.tile(start(robot), (n, 1)) + 0.01 * np.arange(n)[:, None]
    kw = dict(t_final=0.3, dt=DT)  # the last member saturates
    cpp, numpy = (
        ftc.simulate_batch(
            robot, pipelines, reference(robot), q0, engine=e, **kw
        )
        for e in ("cpp", "numpy")
    )
    if not same_operations(robot, exponents_of(first, shared)):
        pytest.skip(
            "NumPy's pow is not libm's here: the members are held to their "
            "loop's sensitivity one by one (test_ofidc_with_its_observer)"
        )
    for x, y in zip(cpp, numpy):
        identical(x, y)
    assert cpp[-1].saturated.any()
    one = ftc.simulate_batch(
        robot,
        pipelines,
        reference(robot),
        q0,
        engine="cpp",
        n_threads=1,
        **kw,
    )
    for x, y in zip(cpp, one):
        np.testing.assert_array_equal(x.q, y.q)


def test_a_rollout_driven_out_is_the_same_failure(arms):
    robot = arms["paper"]
    x, y = agree(
        robot,
        ofidc(robot),
        reference(robot),
        start(robot),
        t_final=1.0,
        dt=DT,
        throw=False,
        record_every=7,
        sensor=SENSORS["encoders"](robot),
        disturbance=disturbances.TorqueDisturbance(
            robot, "step", 1e9, start=0.05
        ),
    )
    assert y.status == -1 and "diverged" in y.message


def test_a_changed_setting_is_seen(arms):
    """What the twin reads matters: another rho, omega or degree moves
    the engine's rollout far beyond any tolerance above."""
    robot = arms["paper"]
    kw = dict(t_final=0.3, dt=DT, sensor=SENSORS["encoders"](robot))
    base = ftc.simulate(
        robot, ofidc(robot), reference(robot), start(robot), **kw
    )
    for changes in (
        {"rho": 2e-4},
        {"omega": 21.0},
        {"degree": -0.11},
        {"discretization": "implicit"},
    ):
        other = ftc.simulate(
            robot,
            ofidc(robot, **changes),
            reference(robot),
            start(robot),
            **kw,
        )
        assert base.engine == other.engine == "cpp"
        assert gap(base, other) > 1e-9, changes


# -- what runs where ------------------------------------------------------
class MyObserver(HomogeneousObserver):
    """A subclass may change the stage: it does not inherit the twin."""


class MyOFIDC(ftc.OutputFeedbackFIDC):
    """A subclass may change the law: it does not inherit the twin."""


def test_the_first_instant_is_the_law_at_the_measurement_at_rest(arms):
    """At k = 0 the observer has no torque to predict with: its estimate
    is the measurement, at rest, with no disturbance, so the first torque
    is the law's at (q_m, 0) (Pipeline.control gives no command then)."""
    robot = arms["ur5"]
    law, traj, q0 = ofidc(robot), reference(robot), start(robot)
    v0 = np.full(robot.nv, 0.1)  # [rad/s]: the plant moves, v_hat = 0
    ro = ftc.simulate(robot, law, traj, q0, v0, t_final=0.01, dt=DT)
    assert ro.engine == "cpp"
    ref, zero = traj(0.0), np.zeros(robot.nv)
    first = law.torque(q0, zero, ref.q, ref.v, ref.a, w=zero)
    np.testing.assert_array_equal(ro.tau[0], first)
    assert not np.array_equal(ro.tau[0], law.torque(q0, v0, *ref))


def test_ofidc_from_encoders_runs_on_the_engine(arms):
    robot = arms["paper"]
    kw = dict(t_final=0.05, dt=DT)
    traj, q0 = reference(robot), start(robot)
    for sensor in (
        sensors.Encoders(robot, 4096),
        sensors.PositionsOnly(robot),
    ):
        ro = ftc.simulate(robot, ofidc(robot), traj, q0, sensor=sensor, **kw)
        assert ro.engine == "cpp", ro.settings.get("engine_reason")
    mine = ftc.simulate(
        robot,
        ofidc(robot),
        traj,
        q0,
        sensor=sensors.Encoders(robot, 4096),
        estimator=MyObserver(robot),
        **kw,
    )
    assert mine.engine == "numpy"
    assert mine.settings["engine_reason"] == (
        "the estimator MyObserver has no twin in the engine"
    )
    law = MyOFIDC(robot, **ftc.OutputFeedbackFIDC.default_gains)
    theirs = ftc.simulate(
        robot, law, traj, q0, sensor=sensors.Encoders(robot, 4096), **kw
    )
    assert theirs.settings["engine_reason"] == (
        "MyOFIDC has no C++ twin in the engine"
    )
    twin = ftc.load_robot("paper_2dof")  # the same arm, another Robot
    other = ftc.simulate(
        robot,
        ofidc(robot),
        traj,
        q0,
        sensor=sensors.Encoders(robot, 4096),
        estimator=HomogeneousObserver(twin),
        **kw,
    )
    assert other.settings["engine_reason"] == (
        "the estimator HomogeneousObserver is built on a robot other than "
        "the law's; its twin runs the law's dynamics"
    )


def test_the_engine_reads_the_observer_by_name(arms):
    """The estimator table both sides read: the twin's parameters are the
    stage's attributes, and its gains the stage's own at the period."""
    from finite_time_ctrl import engine

    robot = arms["paper"]
    table = engine.core().stage_table()["estimator"]
    assert set(table) == {HomogeneousObserver.engine_name}
    entry = table["homogeneous_observer"]
    for discretization, shape in (
        ("explicit", (3, 2)),
        ("implicit", (3, 3, 2)),
    ):
        observer = HomogeneousObserver(robot, discretization=discretization)
        given = engine.parameters(observer, entry["parameters"], 2, dt=DT)
        gains = observer.correction_gains(DT)
        assert gains.shape == shape
        np.testing.assert_array_equal(given["correction_gains"], gains.ravel())
        np.testing.assert_array_equal(given["exponents"], observer.exponents)
        assert given["discretization"] == discretization
        assert given["disturbance"].tolist() == [1.0]


def test_a_misdescribed_observer_is_refused_by_name(arms):
    """The twin checks what it is given against its table and its order."""
    from finite_time_ctrl import engine
    from finite_time_ctrl._compiled_loop import plant_description

    robot = arms["paper"]
    law = ofidc(robot)
    observer = law.default_estimator()
    laws, stages = engine.core().law_table(), engine.core().stage_table()
    law_spec = {
        "name": "ofidc",
        "parameters": engine.parameters(
            law, laws["ofidc"]["parameters"], robot.nv
        ),
    }
    entry = stages["estimator"]["homogeneous_observer"]
    given = engine.parameters(observer, entry["parameters"], robot.nv, dt=DT)

    def build(**changes):
        member = {
            "law": law_spec,
            "estimator": {
                "name": "homogeneous_observer",
                "parameters": {**given, **changes},
            },
        }
        plant = plant_description(ftc.PinocchioPlant(robot), DT)
        engine.core().Batch(engine.dynamics(robot), plant, DT, [member])

    build()  # as described, it is built
    with pytest.raises(ValueError, match="correction_gains must have 6"):
        build(correction_gains=np.ones(4))
    with pytest.raises(ValueError, match="exponents must have 3 values"):
        build(exponents=np.array([0.9, 0.8]))
    with pytest.raises(ValueError, match="discretization must be"):
        build(discretization="rk4")
    with pytest.raises(ValueError, match="reads the parameter 'rho'"):
        build(rho=None)
