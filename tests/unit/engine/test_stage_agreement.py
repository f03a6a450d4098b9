"""Every built-in stage on the engine computes what its NumPy class does.

The NumPy stages are the readable reference; each C++ twin
(src/engine/sensors.cpp, actuators.cpp, disturbances.cpp, sampled.cpp,
exponential.cpp) cites the same equation. The agreement contract of
docs/performance.md, and what each test here holds each twin to:

* **Bit for bit where the same operations run.** A sensor, actuator or
  disturbance is IEEE arithmetic, Pinocchio's integrate and difference
  (the same library on both sides), libm through Python's ``math``
  (``sin``, ``exp``, ``floor``) or NumPy's ``rint`` (``nearbyint``), and
  the Noise stage's standard normals, drawn by NumPy a chunk at a time on
  both paths. Run with IDC (arithmetic and RNEA only) the rollouts are the
  same bits, through chains, batches, chunk boundaries and failures.
  The random multisine is the exception: NumPy's vectorised ``cos`` may
  differ from libm's by an ulp (it does on AVX-512 machines), so it is
  held to the contracting loop's tolerance below.
* **Per call, 1e-12.** A twin that does not run the same operations (the
  exponential step and the damping compensation factor M(q) and
  decompose A = M^-1 D_eff with Eigen, NumPy with LAPACK) is held, for
  one call from the same state, to the error both decompositions carry:
  :func:`decomposition_tolerance`.
* **Per rollout of a contracting loop** (IDC, a Lipschitz closed loop),
  RTOL = 1e-12 of the largest value, as tests/unit/engine/
  test_agreement.py derives: per-step differences of ~1e-16 relative
  stay near 1e-14 when the loop contracts.
* **Per rollout of a finite-time law** (FIDC's Sig(e)^a, the sampled
  laws' implicit steps: not Lipschitz at zero error, so round-off grows),
  the loop's own sensitivity to a last-bit change: the largest difference
  of NumPy rollouts from starts 1e-15 rad apart, times 10
  (:func:`sensitivity`); bit-identity where the same operations run.
"""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import actuators, disturbances, sensors
from finite_time_ctrl.controllers import SampledDampingCompensation
from finite_time_ctrl.paper import Q0
from finite_time_ctrl.trajectories import PaperTrajectory, Quintic, Sinusoid

RTOL = 1e-12
EPS = np.finfo(float).eps
ARRAYS = ("q", "v", "tau", "q_d", "v_d", "a_d", "e", "de")


def identical(x, y):
    """Two rollouts are the same bits, with the same outcome."""
    assert x.engine == "cpp" and y.engine == "numpy", y.settings.get(
        "engine_reason"
    )
    assert (x.status, x.message) == (y.status, y.message)
    for name in ("t", *ARRAYS):
        np.testing.assert_array_equal(getattr(x, name), getattr(y, name))
    if y.saturated is None:
        assert x.saturated is None
    else:
        np.testing.assert_array_equal(x.saturated, y.saturated)


def gap(x, y) -> float:
    """The largest difference of two rollouts' states and torques."""
    return max(
        float(np.max(np.abs(getattr(x, a) - getattr(y, a))))
        for a in ("q", "v", "tau")
    )


def close(x, y, rtol=RTOL):
    """Two rollouts agree to ``rtol`` of each array's largest value."""
    assert x.engine == "cpp" and y.engine == "numpy"
    assert (x.status, x.message) == (y.status, y.message)
    for name in ARRAYS:
        a, b = getattr(x, name), getattr(y, name)
        scale = max(1.0, float(np.max(np.abs(b))))
        assert float(np.max(np.abs(a - b))) <= rtol * scale, name


def both(plant, controller, trajectory, q0, v0=None, **kw):
    return tuple(
        ftc.simulate(plant, controller, trajectory, q0, v0, engine=e, **kw)
        for e in ("cpp", "numpy")
    )


def sensitivity(plant, controller, trajectory, q0, reference, **kw):
    """10x the loop's own change under a last-bit change of its start.

    The largest difference of NumPy rollouts from starts 1e-15 rad apart
    (three directions) from ``reference``, times 10 for the differences
    being injected at every step rather than once, plus the 1e-12 of the
    contracting loops.
    """
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(3):
        nudged = np.asarray(q0) + 1e-15 * rng.choice([-1.0, 1.0], len(q0))
        other = ftc.simulate(
            plant, controller, trajectory, nudged, engine="numpy", **kw
        )
        worst = max(worst, gap(other, reference))
    scale = max(float(np.abs(getattr(reference, a)).max()) for a in "q")
    return 10.0 * worst + RTOL * max(1.0, scale)


def decomposition_tolerance(robot, q, dt):
    r"""The error of f(A) x through a decomposition of A = M^-1 D_eff.

    A backward-stable factorisation and eigensolver (LAPACK's, Eigen's)
    return the decomposition of S + E with |E| <= c nv eps |S|: each rate
    carries an absolute error of about nv eps lambda_max, which moves
    e^(-h lambda) of a slow mode by h nv eps lambda_max, and the back
    transformation L^-T amplifies by kappa(L) = sqrt(cond M). Both paths
    carry such an error; 64 is the constant c with room for both.
    """
    kappa = float(np.sqrt(np.linalg.cond(robot.mass_matrix(q))))
    stiff = max(1.0, dt * robot.dissipation_rate(q))
    return 64.0 * robot.nv * EPS * kappa * stiff


@pytest.fixture(scope="module")
def arm():
    return ftc.load_robot("paper_2dof")


@pytest.fixture(scope="module")
def arms(arm):
    ur5 = ftc.load_robot("ur5")
    return {
        "mimic": arm,
        "plain": ur5,
        "continuous": ftc.load_robot("double_pendulum_continuous"),
    }


def start(robot):
    if robot.name == "paper_2dof":
        return np.asarray(Q0, float)
    return robot.integrate(robot.neutral(), np.linspace(0.2, -0.2, robot.nv))


def reference(robot):
    if robot.name == "paper_2dof":
        return PaperTrajectory()
    return Sinusoid(robot, amplitude=0.3, frequency=2.0)


#: Stages of every kind, built on a robot; the rollout's keywords.
CONDITIONS = {
    "noise": lambda r: dict(sensor=sensors.Noise(r, 1e-4, 1e-3, seed=3)),
    "quantization": lambda r: dict(sensor=sensors.Quantization(r, 4096)),
    "offset": lambda r: dict(sensor=sensors.Offset(r, 0.01)),
    "velocity_from_positions": lambda r: dict(
        sensor=[sensors.PositionsOnly(r), sensors.VelocityFromPositions(r, 50)]
    ),
    "raw_difference": lambda r: dict(
        sensor=[
            sensors.PositionsOnly(r),
            sensors.VelocityFromPositions(r, np.inf),
        ]
    ),
    "encoders": lambda r: dict(
        sensor=[
            sensors.Encoders(r, 4096, noise=1e-5, offset=0.002, seed=2),
            sensors.VelocityFromPositions(r, 30.0),
        ]
    ),
    "measurement_delay": lambda r: dict(
        sensor=[sensors.Noise(r, 1e-4), sensors.MeasurementDelay(r, 3)]
    ),
    "torque_delay": lambda r: dict(actuator=actuators.TorqueDelay(r, 2)),
    "rate_limit": lambda r: dict(actuator=actuators.TorqueRateLimit(r, 300.0)),
    "saturation_in_a_chain": lambda r: dict(
        actuator=[actuators.Saturation(r, 5.0), actuators.TorqueDelay(r, 1)],
        saturate=True,
    ),
    "constant": lambda r: dict(
        disturbance=disturbances.TorqueDisturbance(r, "constant", 2.0)
    ),
    "step": lambda r: dict(
        disturbance=disturbances.TorqueDisturbance(
            r, "step", 2.0, start=0.1, joints=[0]
        )
    ),
    "sine": lambda r: dict(
        disturbance=disturbances.TorqueDisturbance(
            r, "sine", 2.0, frequency=3.0, phase=0.4
        )
    ),
    "impulses": lambda r: dict(
        disturbance=disturbances.TorqueDisturbance(
            r, "impulse", 5.0, start=0.05, width=0.01, every=0.07
        )
    ),
    "sum": lambda r: dict(
        disturbance=[
            disturbances.TorqueDisturbance(r, "sine", 1.0),
            disturbances.TorqueDisturbance(r, "impulse", 3.0, start=0.1),
        ]
    ),
}


@pytest.mark.parametrize("kind", ["mimic", "plain", "continuous"])
@pytest.mark.parametrize("condition", sorted(CONDITIONS))
def test_every_stage_is_the_same_bits(arms, kind, condition):
    robot = arms[kind]
    x, y = both(
        robot,
        ftc.IDC(robot, Kp=50.0, Kd=25.0),
        reference(robot),
        start(robot),
        t_final=0.2,
        dt=1e-3,
        **CONDITIONS[condition](robot),
    )
    identical(x, y)


def test_the_random_multisine_agrees_to_the_contracting_loops_tolerance(
    arms,
):
    """NumPy's vectorised cos against libm's: an ulp at most per value."""
    robot = arms["plain"]
    x, y = both(
        robot,
        ftc.IDC(robot, Kp=50.0, Kd=25.0),
        reference(robot),
        start(robot),
        t_final=0.3,
        dt=1e-3,
        disturbance=disturbances.TorqueDisturbance(
            robot, "random", 2.0, seed=5
        ),
    )
    close(x, y)


def test_a_finite_time_law_behind_sensors_and_actuators(arms):
    """FIDC: libm's pow against NumPy's, within the loop's sensitivity."""
    robot = arms["plain"]
    ctrl = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    q0, traj = start(robot), reference(robot)
    kw = dict(
        t_final=0.5,
        dt=1e-3,
        sensor=[sensors.Encoders(robot, 2**16, noise=1e-6, seed=1)]
        + [sensors.VelocityFromPositions(robot, 40.0)],
        actuator=actuators.TorqueDelay(robot, 1),
        disturbance=disturbances.TorqueDisturbance(robot, "sine", 1.0),
    )
    x, y = both(robot, ctrl, traj, q0, **kw)
    assert gap(x, y) <= sensitivity(robot, ctrl, traj, q0, y, **kw)


def test_a_batch_with_its_own_stages_per_member(arm):
    """Members differ in their stages, seeds and disturbances; members
    that share one Noise stage share its draws as the NumPy loop does
    (a stacked group draws for all its rows; two groups of one stage
    each draw their own stream)."""
    shared = sensors.Noise(arm, 1e-4, 1e-3, seed=9)
    idc = ftc.IDC(arm, Kp=50.0, Kd=25.0)
    pipelines = [
        ftc.Pipeline(idc, sensor=shared),
        ftc.Pipeline(ftc.IDC(arm, Kp=80.0, Kd=30.0), sensor=shared),
        ftc.Pipeline(ftc.PID(arm, Kp=50, Ki=80, Kd=25), sensor=shared),
        ftc.Pipeline(idc, sensor=sensors.Noise(arm, 1e-4, seed=4)),
        ftc.Pipeline(
            idc,
            sensor=sensors.MeasurementDelay(arm, 2),
            actuator=actuators.TorqueRateLimit(arm, 500.0),
        ),
        ftc.Pipeline(idc, actuator=actuators.TorqueDelay(arm, 3)),
    ]
    kicks = [
        None,
        disturbances.TorqueDisturbance(arm, "step", 1.0, start=0.05),
        None,
        disturbances.TorqueDisturbance(arm, "sine", 2.0),
        None,
        disturbances.TorqueDisturbance(arm, "constant", -1.0),
    ]
    q0 = np.tile(Q0, (6, 1)) + 0.01 * np.arange(6)[:, None]
    kw = dict(t_final=0.3, dt=1e-3, disturbance=kicks, saturate=True)
    cpp, numpy = (
        ftc.simulate_batch(
            arm, pipelines, PaperTrajectory(), q0, engine=e, **kw
        )
        for e in ("cpp", "numpy")
    )
    for x, y in zip(cpp, numpy):
        identical(x, y)
    one = ftc.simulate_batch(
        arm, pipelines, PaperTrajectory(), q0, engine="cpp", n_threads=1, **kw
    )
    for x, y in zip(cpp, one):
        np.testing.assert_array_equal(x.q, y.q)


def test_draws_across_chunks_and_many_members(arms):
    """The engine's chunks (ROBOT_STEPS_PER_CALL over the members) and the
    NumPy stage's own draws (4096 instants) are cut differently; the
    stream is one."""
    robot = arms["plain"]
    members = 32  # the engine's chunk is 100 000 // 32 = 3125 periods
    noise = sensors.Noise(robot, 1e-4, 1e-3, seed=11)
    ctrl = ftc.IDC(robot, Kp=50.0, Kd=25.0)
    q0 = np.tile(start(robot), (members, 1))
    kw = dict(t_final=0.45, dt=1e-4, sensor=noise, record_every=50)
    cpp, numpy = (
        ftc.simulate_batch(robot, ctrl, reference(robot), q0, engine=e, **kw)
        for e in ("cpp", "numpy")
    )
    for x, y in zip(cpp, numpy):
        identical(x, y)
    assert not np.array_equal(cpp[0].q, cpp[1].q)  # members draw apart


def test_a_disturbance_that_drives_the_plant_out_is_the_same_failure(arm):
    ctrl = ftc.IDC(arm, Kp=50.0, Kd=25.0)
    x, y = both(
        arm,
        ctrl,
        PaperTrajectory(),
        Q0,
        t_final=1.0,
        dt=1e-3,
        throw=False,
        record_every=7,
        disturbance=disturbances.TorqueDisturbance(arm, "step", 1e9),
    )
    assert y.status == -1 and "diverged" in y.message
    identical(x, y)


# -- the plant's exponential RK4 ------------------------------------------
@pytest.fixture(scope="module")
def stiff():
    """Arms whose dissipation the plant steps exponentially at 1 ms."""
    z1 = ftc.load_robot("z1")  # damping 1-2 N m s/rad, friction 1-2 N m
    paper = ftc.load_robot("paper_2dof")
    paper.damping = [400.0, 300.0]  # [N m s/rad]
    paper.coulomb_friction = [0.5, 0.3]  # [N m]
    continuous = ftc.load_robot("double_pendulum_continuous")
    continuous.damping = [5.0, 4.0]  # [N m s/rad]
    out = {"z1": z1, "mimic": paper, "continuous": continuous}
    for robot in out.values():
        assert ftc.PinocchioPlant(robot).steps_exponentially(1e-3)
    return out


def mid_start(robot):
    if robot.name == "z1":
        return 0.5 * (robot.lower_position_limit + robot.upper_position_limit)
    return start(robot)


@pytest.mark.parametrize("kind", ["z1", "mimic", "continuous"])
def test_one_exponential_step_per_call(stiff, kind):
    robot = stiff[kind]
    q0 = mid_start(robot)
    v0 = np.linspace(-0.5, 0.5, robot.nv)  # [rad/s], friction's band and out
    traj = Quintic(robot, q0, offset=0.2, duration=0.5)
    x, y = both(
        robot,
        ftc.IDC(robot, Kp=50.0, Kd=25.0),
        traj,
        q0,
        v0,
        t_final=1e-3,
        dt=1e-3,
    )
    np.testing.assert_array_equal(x.tau[0], y.tau[0])  # the same law
    tol = decomposition_tolerance(robot, q0, 1e-3)
    for name in ("q", "v"):
        a, b = getattr(x, name)[1], getattr(y, name)[1]
        assert np.max(np.abs(a - b)) <= tol * max(1.0, np.abs(b).max()), name


@pytest.mark.parametrize("kind", ["z1", "mimic", "continuous"])
def test_exponential_rollouts(stiff, kind):
    """IDC contracts: the per-call error stays the per-call error."""
    robot = stiff[kind]
    q0 = mid_start(robot)
    traj = Quintic(robot, q0, offset=0.2, duration=0.2)
    x, y = both(
        robot,
        ftc.IDC(robot, Kp=50.0, Kd=25.0),
        traj,
        robot.integrate(q0, np.full(robot.nv, 0.05)),
        t_final=0.3,
        dt=1e-3,
    )
    assert x.settings["plant"]["dissipation"]["exponential"]
    close(x, y, rtol=max(RTOL, decomposition_tolerance(robot, q0, 1e-3)))


def test_exponential_step_of_a_finite_time_law(stiff):
    robot = stiff["z1"]
    q0 = mid_start(robot)
    traj = Quintic(robot, q0, q0 + 0.2, duration=0.3)
    ctrl = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    kw = dict(t_final=0.5, dt=1e-3)
    x, y = both(robot, ctrl, traj, q0 + 0.05, **kw)
    assert gap(x, y) <= sensitivity(robot, ctrl, traj, q0 + 0.05, y, **kw)


def test_an_exponential_step_whose_mass_matrix_is_not_positive_definite(
    arm,
):
    robot = ftc.Robot(arm.model.copy(), name="negative_inertia")
    inertia = robot.model.inertias[2]
    inertia.mass = -abs(inertia.mass)  # M(q) is indefinite
    robot.model.inertias[2] = inertia
    robot.damping = [5.0, 5.0]  # [N m s/rad]
    x, y = both(
        ftc.PinocchioPlant(robot, dissipation="implicit"),
        ftc.IDC(robot, Kp=50.0, Kd=25.0),
        PaperTrajectory(),
        Q0,
        t_final=0.05,
        dt=1e-3,
        throw=False,
    )
    assert "mass matrix stopped being positive definite" in y.message
    assert (x.status, x.message) == (y.status, y.message)


# -- laws that know their torque is held ----------------------------------
@pytest.fixture(scope="module")
def mild():
    """Arms with damping and friction mild at 1 ms (explicit plant steps).

    There T trace(M^-1 D_eff) <= 0.5 and the engine's compensation sums
    the Taylor series of its functions of T A instead of decomposing A
    (src/engine/sampled.cpp): the same functions, another evaluation.
    """
    paper = ftc.load_robot("paper_2dof")
    paper.damping = [3.0, 2.0]  # [N m s/rad]
    paper.coulomb_friction = [0.3, 0.2]  # [N m]
    ur5 = ftc.load_robot("ur5")
    ur5.damping = np.linspace(0.1, 0.3, 6)  # [N m s/rad]
    out = {"mimic": paper, "plain": ur5}
    for robot in out.values():
        assert not ftc.PinocchioPlant(robot).steps_exponentially(1e-3)
    return out


def series_bound(robot, q, v, dt):
    """T trace(M^-1 D_eff), the bound on T rho(A) the engine tests."""
    vs = robot.coulomb_velocity
    d_eff = robot.damping + robot.coulomb_friction / vs / np.cosh(v / vs) ** 2
    m_inv = np.diag(np.linalg.inv(robot.mass_matrix(q)))
    return dt * float(np.sum(d_eff * m_inv))


@pytest.mark.parametrize(
    "kind", ["stiff-z1", "stiff-mimic", "mild-mimic", "mild-plain"]
)
def test_the_damping_compensation_per_call_and_per_rollout(stiff, mild, kind):
    which, name = kind.split("-")
    robot = (stiff if which == "stiff" else mild)[name]
    q0 = mid_start(robot)
    traj = Quintic(robot, q0, offset=0.2, duration=0.2)
    v0 = np.linspace(-0.3, 0.3, robot.nv)  # [rad/s]
    assert (series_bound(robot, q0, v0, 1e-3) <= 0.5) == (which == "mild")
    law = SampledDampingCompensation(ftc.IDC(robot, Kp=50.0, Kd=25.0))
    x, y = both(robot, law, traj, q0, v0, t_final=0.3, dt=1e-3)
    tol = decomposition_tolerance(robot, q0, 1e-3)
    first = np.max(np.abs(x.tau[0] - y.tau[0]))
    assert first <= tol * max(1.0, np.abs(y.tau[0]).max())  # one call
    close(x, y, rtol=max(RTOL, tol))  # IDC's loop contracts


def test_the_damping_compensation_of_a_finite_time_law(stiff):
    robot = stiff["z1"]
    q0 = mid_start(robot)
    traj = Quintic(robot, q0, q0 + 0.2, duration=0.3)
    law = SampledDampingCompensation(ftc.FIDC(robot, Kp=50, Kd=25, a1=0.5))
    kw = dict(t_final=0.5, dt=1e-3)
    x, y = both(robot, law, traj, q0 + 0.05, **kw)
    assert gap(x, y) <= sensitivity(robot, law, traj, q0 + 0.05, y, **kw)


def test_the_compensation_of_a_robot_without_dissipation_is_its_law(arm):
    law = SampledDampingCompensation(ftc.IDC(arm, Kp=50.0, Kd=25.0))
    x, y = both(arm, law, PaperTrajectory(), Q0, t_final=0.2, dt=1e-3)
    identical(x, y)


@pytest.mark.parametrize(
    "make",
    [
        lambda r: ftc.SampledFIDC(r, Kp=50.0, Kd=25.0, a1=0.5),
        lambda r: ftc.ImplicitCTSM(r, **ftc.CTSM.default_gains),
    ],
    ids=["sampled_fidc", "implicit_ctsm"],
)
@pytest.mark.parametrize("kind", ["mimic", "continuous"])
def test_the_sampled_data_laws(arms, kind, make):
    """The same implicit steps and Newton steps, joint by joint and in
    the same order: bit for bit where libm's pow is NumPy's, else within
    the loop's sensitivity."""
    robot = arms[kind]
    ctrl = make(robot)
    q0, traj = start(robot), reference(robot)
    kw = dict(t_final=0.2, dt=1e-3)
    x, y = both(robot, ctrl, traj, q0, **kw)
    assert x.engine == "cpp" and x.success == y.success
    assert gap(x, y) <= sensitivity(robot, ctrl, traj, q0, y, **kw)


def test_a_sampled_law_predicting_with_an_exponential_model(stiff):
    """SampledFIDC's model of a stiff arm steps as that plant does."""
    robot = stiff["mimic"]
    ctrl = ftc.SampledFIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    assert ctrl.prediction_plant.steps_exponentially(1e-3)
    kw = dict(t_final=0.05, dt=1e-3)
    x, y = both(robot, ctrl, PaperTrajectory(), Q0, **kw)
    assert gap(x, y) <= sensitivity(
        robot, ctrl, PaperTrajectory(), Q0, y, **kw
    )


def test_a_batch_of_sampled_laws_is_each_member_alone(arm):
    """Each member runs its own iterations on the engine, as ``simulate``
    does on NumPy (test_the_sampled_data_laws holds the two to each
    other). The NumPy batch iterates its stacked members in lockstep
    until all have converged, so one member's extra iterations move
    another's result within the iterations' tolerance: the engine's batch
    is the NumPy path's single rollouts, not its batch."""
    laws = [
        ftc.SampledFIDC(arm, Kp=50.0, Kd=25.0, a1=0.5),
        ftc.SampledFIDC(arm, Kp=40.0, Kd=20.0, a1=0.6),
        ftc.ImplicitCTSM(arm, **ftc.CTSM.default_gains),
    ]
    q0 = np.tile(Q0, (3, 1)) + 0.02 * np.arange(3)[:, None]
    kw = dict(t_final=0.3, dt=1e-3)
    batch = ftc.simulate_batch(
        arm, laws, PaperTrajectory(), q0, engine="cpp", n_threads=2, **kw
    )
    for i, ctrl in enumerate(laws):
        alone = ftc.simulate(
            arm, ctrl, PaperTrajectory(), q0[i], engine="cpp", **kw
        )
        np.testing.assert_array_equal(batch[i].tau, alone.tau)
