"""The engine computes the NumPy path's rollouts: one law, two languages.

The NumPy laws are the readable reference; each C++ twin
(src/engine/laws.cpp) cites the same equation. These tests run both on
every built-in law, robot kind (plain, mimic, continuous joints, locked
joints, damping and friction) and trajectory kind, single rollouts and
batches, through saturation and divergence, and hold them to

    |engine - numpy| <= 1e-12 * max(1, max |numpy|)   (per array).

Why 1e-12: the twins perform the same IEEE operations in the same order,
except libm's pow and tanh against NumPy's vectorised ones (about an ulp
each), Eigen's against BLAS's summation order in CFPD+'s C(q, v) v_d, and
a Cholesky against an LU solve for mimic models with nv > 2. Those are
~1e-16 relative per step; the closed loops here contract, so they stay
near 1e-14 over these horizons. 1e-12 leaves a margin of about 100, while
a wrong term, sign or gain differs by 1e-6 or more (see
test_a_changed_gain_is_seen).
"""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import registry
from finite_time_ctrl.paper import Q0
from finite_time_ctrl.trajectories import (
    PaperTrajectory,
    Quintic,
    SampledTrajectory,
    Sinusoid,
    Spline,
)

RTOL = 1e-12
LAWS = ("fidc", "idc", "ctsm", "cfpd", "pid")
ARRAYS = ("t", "q", "v", "tau", "q_d", "v_d", "a_d", "e", "de")


def close(a, b):
    scale = max(1.0, float(np.max(np.abs(b)))) if b.size else 1.0
    return float(np.max(np.abs(a - b), initial=0.0)) <= RTOL * scale


def assert_same(x, y):
    """Two rollouts agree array by array, with the same outcome."""
    assert x.engine == "cpp" and y.engine == "numpy"
    assert (x.status, x.message) == (y.status, y.message)
    for name in ARRAYS:
        a, b = getattr(x, name), getattr(y, name)
        assert a.shape == b.shape, name
        assert close(a, b), (name, float(np.max(np.abs(a - b))))
    if y.saturated is None:
        assert x.saturated is None
    else:
        np.testing.assert_array_equal(x.saturated, y.saturated)


def explicit(robot, substeps=None, integrator="rk4"):
    """The plant with its dissipation in the integrator's explicit steps.

    The laws are compared here on the integrators' own steps; the
    exponential RK4 of stiff damping, which the engine has too, is
    compared in test_stage_agreement.py.
    """
    return ftc.PinocchioPlant(
        robot, substeps, integrator=integrator, dissipation="explicit"
    )


def both(plant, controller, trajectory, q0, **kw):
    if isinstance(plant, ftc.Robot):
        plant = explicit(
            plant, kw.pop("substeps", None), kw.pop("integrator", "rk4")
        )
    return (
        ftc.simulate(plant, controller, trajectory, q0, engine="cpp", **kw),
        ftc.simulate(plant, controller, trajectory, q0, engine="numpy", **kw),
    )


def law(name, robot, q0):
    cls = registry.of("law").get(name)
    return cls(robot, **cls.default_gains_for(robot, q0))


@pytest.fixture(scope="module")
def robots():
    ur5 = ftc.load_robot("ur5")
    damped = ftc.load_robot("ur5")
    damped.damping = np.linspace(0.5, 2.0, 6)  # [N m s/rad]
    damped.coulomb_friction = np.linspace(0.1, 0.4, 6)  # [N m]
    return {
        "plain": ur5,
        "mimic": ftc.load_robot("paper_2dof"),
        "mimic_nv8": ftc.load_robot("panda"),
        "continuous": ftc.load_robot("double_pendulum_continuous"),
        "locked": ftc.load_robot(
            "panda", locked_joints=("panda_finger_joint1",)
        ),
        "damped": damped,
    }


def start(robot):
    """An initial state off the reference: the errors are not small."""
    if robot.name == "paper_2dof":
        return np.asarray(Q0, float)
    dv = np.linspace(0.2, -0.2, robot.nv)
    return robot.integrate(robot.neutral(), dv)


@pytest.mark.parametrize(
    "kind", ["plain", "mimic", "mimic_nv8", "continuous", "locked", "damped"]
)
@pytest.mark.parametrize("name", LAWS)
def test_every_law_on_every_robot_kind(robots, kind, name):
    robot = robots[kind]
    q0 = start(robot)
    trajectory = (
        PaperTrajectory()
        if robot.name == "paper_2dof"
        else Sinusoid(robot, amplitude=0.3, frequency=2.0)
    )
    x, y = both(
        robot, law(name, robot, q0), trajectory, q0, t_final=0.3, dt=1e-3
    )
    assert x.success and len(x) == 301
    assert_same(x, y)


@pytest.mark.parametrize("method", ["midpoint", "euler"])
@pytest.mark.parametrize("kind", ["mimic", "continuous", "damped"])
def test_every_integrator(robots, kind, method):
    robot = robots[kind]
    q0 = start(robot)
    trajectory = (
        PaperTrajectory()
        if robot.name == "paper_2dof"
        else Sinusoid(robot, amplitude=0.3, frequency=2.0)
    )
    x, y = both(
        robot,
        law("fidc", robot, q0),
        trajectory,
        q0,
        t_final=0.3,
        dt=1e-3,
        integrator=method,
        substeps=2,
    )
    assert_same(x, y)


def test_every_trajectory_kind(robots):
    robot = robots["plain"]
    q0 = start(robot)
    n = robot.nq
    t = np.linspace(0.0, 0.5, 11)
    samples = robot.neutral() + 0.2 * np.sin(3.0 * t)[:, None] * np.ones(n)
    trajectories = [
        Sinusoid(robot, amplitude=0.3, frequency=2.0, phase=0.5),
        Quintic(robot, robot.neutral(), robot.neutral() + 0.4, duration=0.3),
        Spline(
            robot,
            [0.0, 0.2, 0.5],
            [robot.neutral(), robot.neutral() + 0.3, robot.neutral() - 0.1],
        ),
        SampledTrajectory(robot, t, samples),
    ]
    ctrl = law("fidc", robot, q0)
    for trajectory in trajectories:
        x, y = both(robot, ctrl, trajectory, q0, t_final=0.5, dt=1e-3)
        assert_same(x, y)


def test_saturation(robots):
    robot = robots["plain"]
    q0 = robot.neutral() + 1.0  # far from the reference: the law saturates
    ctrl = law("fidc", robot, q0)
    x, y = both(
        robot,
        ctrl,
        Sinusoid(robot, amplitude=0.3, frequency=2.0),
        q0,
        t_final=0.3,
        dt=1e-3,
        saturate=True,
    )
    assert y.saturated.any() and not y.saturated.all()
    assert_same(x, y)


@pytest.mark.parametrize("record_every", [1, 7])
def test_divergence_is_the_same_failure(robots, record_every):
    robot = robots["mimic"]
    # Kp dt^2 = 1e2: the sampled loop is unstable and leaves STATE_BOUND.
    ctrl = ftc.IDC(robot, Kp=1e6, Kd=2e3)
    x, y = both(
        robot,
        ctrl,
        PaperTrajectory(),
        Q0,
        t_final=1.0,
        dt=1e-2,
        throw=False,
        record_every=record_every,
    )
    assert y.status == -1 and "diverged" in y.message
    assert_same(x, y)


def test_a_mass_matrix_that_is_not_positive_definite(robots):
    robot = ftc.Robot(robots["mimic"].model.copy(), name="negative_inertia")
    inertia = robot.model.inertias[2]
    inertia.mass = -abs(inertia.mass)  # M(q) is indefinite
    robot.model.inertias[2] = inertia
    ctrl = ftc.FIDC(robot, Kp=50, Kd=25, a1=0.5)
    x, y = both(
        robot,
        ctrl,
        PaperTrajectory(),
        Q0,
        t_final=0.05,
        dt=1e-3,
        throw=False,
    )
    assert "mass matrix stopped being positive definite" in y.message
    assert_same(x, y)


def test_a_batch_of_mixed_laws_gains_and_references(robots):
    robot = robots["plain"]
    n = 6
    q0 = np.stack([start(robot) + 0.05 * i for i in range(n)])
    controllers = [
        law("fidc", robot, q0[0]),
        ftc.FIDC(robot, Kp=80.0, Kd=30.0, a1=0.6),
        law("idc", robot, q0[0]),
        law("ctsm", robot, q0[0]),
        law("cfpd", robot, q0[0]),
        law("pid", robot, q0[0]),
    ]
    trajectories = [
        Sinusoid(robot, amplitude=0.3, frequency=2.0),
        Sinusoid(robot, amplitude=0.2, frequency=3.0),
    ] * 3
    kw = dict(t_final=0.3, dt=1e-3, saturate=True)
    cpp = ftc.simulate_batch(
        robot,
        controllers,
        trajectories,
        q0,
        engine="cpp",
        n_threads=2,
        **kw,
    )
    numpy = ftc.simulate_batch(
        robot, controllers, trajectories, q0, engine="numpy", **kw
    )
    one_thread = ftc.simulate_batch(
        robot,
        controllers,
        trajectories,
        q0,
        engine="cpp",
        n_threads=1,
        **kw,
    )
    for i in range(n):
        assert_same(cpp[i], numpy[i])
        # Threads only share the work: the same bits.
        np.testing.assert_array_equal(cpp[i].q, one_thread[i].q)
        single = ftc.simulate(
            robot, controllers[i], trajectories[i], q0[i], engine="cpp", **kw
        )
        np.testing.assert_array_equal(cpp[i].tau, single.tau)


def test_a_batch_where_some_members_diverge(robots):
    robot = robots["mimic"]
    stable = ftc.IDC(robot, Kp=50.0, Kd=25.0)
    unstable = ftc.IDC(robot, Kp=1e6, Kd=2e3)
    controllers = [stable, unstable, stable, unstable]
    q0 = np.tile(Q0, (4, 1))
    kw = dict(t_final=0.5, dt=1e-2, throw=False, record_every=3)
    cpp = ftc.simulate_batch(
        robot, controllers, PaperTrajectory(), q0, engine="cpp", **kw
    )
    numpy = ftc.simulate_batch(
        robot, controllers, PaperTrajectory(), q0, engine="numpy", **kw
    )
    assert [r.success for r in numpy] == [True, False, True, False]
    for x, y in zip(cpp, numpy):
        assert_same(x, y)


def test_model_mismatch_and_a_long_rollout_in_chunks(robots):
    """The controller's robot differs from the plant's; > 1 chunk."""
    plant = robots["mimic"]
    nominal = ftc.load_robot("paper_2dof")
    nominal.damping = np.array([0.1, 0.2])  # a model the plant lacks
    ctrl = law("fidc", nominal, Q0)
    x, y = both(plant, ctrl, PaperTrajectory(), Q0, t_final=5.0, dt=1e-3)
    assert len(x) == 5001  # more than one chunk of 4096 periods
    assert_same(x, y)


def test_a_changed_gain_is_seen(robots):
    """The tolerance is tight enough to see a gain changed by 1e-6."""
    robot = robots["mimic"]
    x, _ = both(
        robot,
        ftc.FIDC(robot, Kp=50, Kd=25, a1=0.5),
        PaperTrajectory(),
        Q0,
        t_final=0.3,
        dt=1e-3,
    )
    z = ftc.simulate(
        robot,
        ftc.FIDC(robot, Kp=50 * (1 + 1e-6), Kd=25, a1=0.5),
        PaperTrajectory(),
        Q0,
        t_final=0.3,
        dt=1e-3,
        engine="numpy",
    )
    assert not close(x.tau, z.tau)


def test_chunk_boundaries_do_not_show(robots):
    """A horizon longer than one engine call (4096 periods: the chunk in
    which the reference is sampled) gives the same record."""
    robot = robots["mimic"]
    controllers = [
        ftc.IDC(robot, Kp=50.0, Kd=25.0),
        ftc.IDC(robot, Kp=1e6, Kd=2e3),
    ] * 2
    q0 = np.tile(Q0, (4, 1))
    kw = dict(t_final=0.5, dt=1e-4, throw=False, record_every=7)
    cpp = ftc.simulate_batch(
        robot, controllers, PaperTrajectory(), q0, engine="cpp", **kw
    )
    numpy = ftc.simulate_batch(
        robot, controllers, PaperTrajectory(), q0, engine="numpy", **kw
    )
    for x, y in zip(cpp, numpy):
        assert_same(x, y)


@pytest.mark.parametrize("name", ["cfpd", "fidc"])
def test_over_long_horizons_finite_time_laws_agree_to_their_own_sensitivity(
    robots, name
):
    """What the two paths agree to when the closed loop is not Lipschitz.

    A finite-time law's feedback Sig(e)^a, a < 1, has unbounded slope at
    e = 0, so a last-bit difference (libm's pow against NumPy's, Eigen's
    summation order against BLAS's) is amplified as the error settles:
    CFPD+ on the UR5 over 2 s differs by a few 1e-6 relative. That is no
    error of either path: the NumPy path differs from itself by as much
    when the start moves by 1e-15 rad. The bound is therefore the loop's
    own sensitivity, measured here: the largest difference of NumPy
    rollouts from starts 1e-15 rad apart (three directions), times 10 for
    the differences being injected at every step rather than once.
    """
    robot = robots["plain"]
    q0 = start(robot)
    traj = Quintic(robot, q0, offset=0.3, duration=1.0)
    ctrl = law(name, robot, q0)
    kw = dict(t_final=2.0, dt=1e-3)
    cpp, ref = both(robot, ctrl, traj, q0, **kw)
    plant = explicit(robot)
    rng = np.random.default_rng(7)
    sensitivity = 0.0
    for _ in range(3):
        nudged = q0 + 1e-15 * rng.choice([-1.0, 1.0], robot.nq)
        other = ftc.simulate(plant, ctrl, traj, nudged, engine="numpy", **kw)
        sensitivity = max(sensitivity, float(np.abs(other.q - ref.q).max()))
    gap = float(np.abs(cpp.q - ref.q).max())
    assert gap <= 10.0 * sensitivity + 1e-12 * float(np.abs(ref.q).max())
    # Per call, the two are the same law to 1e-12 at every recorded state.
    k = len(ref.t) // 2
    x = (ref.q[k], ref.v[k], ref.q_d[k], ref.v_d[k], ref.a_d[k])
    one = ctrl.torque(*x)
    numpy_one = ctrl.batch_torques(*(a[None] for a in x))[0]
    np.testing.assert_allclose(one, numpy_one, rtol=1e-12, atol=1e-12)
