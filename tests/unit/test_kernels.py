"""The compiled kernels (``finite_time_ctrl._kernels``) against NumPy.

The kernels repeat the NumPy expressions of the control laws and of RK4
operation for operation, in the same order, and leave the fractional
powers to NumPy; +, -, *, /, fabs, copysign and sqrt are correctly rounded
in IEEE 754 whoever evaluates them. So every comparison here is bitwise
(on the int64 views of the doubles, which also tell -0.0 from +0.0), not
to a tolerance: a reordered sum, a fused multiply-add, or the C library's
``pow`` in place of NumPy's (they differ in the last bit for a few per
cent of arguments on AVX-512 CPUs) would each show up as a last-bit
difference, which the finite-time laws then amplify along a rollout.

The NumPy path is selected by setting ``_fast.kernels`` to None, as
``FTC_KERNELS=0`` does at import, and the compiled one by setting it to
the built module (so these tests compare both paths whatever
``FTC_KERNELS`` says); robots bind their forward dynamics when they are
built, so each path builds its own.
"""

from __future__ import annotations

import contextlib
import copy
import os
import pickle
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import _fast
from finite_time_ctrl._batch_kernels import _batched_torque
from finite_time_ctrl.simulate import _rk4_euclidean
from finite_time_ctrl.trajectories import PaperTrajectory

needs_kernels = pytest.mark.skipif(
    not _fast.built,
    reason="the C extension was not built (no compiler at install time); "
    "CI requires it (test_ci_runs_with_the_kernels)",
)


def bits(x):
    return np.ascontiguousarray(x, dtype=float).view(np.int64)


def assert_same_bits(a, b):
    np.testing.assert_array_equal(bits(a), bits(b))


@contextlib.contextmanager
def _path(kernels):
    saved = _fast.kernels
    _fast.kernels = kernels
    try:
        yield
    finally:
        _fast.kernels = saved


def numpy_path():
    return _path(None)


def compiled_path():
    # Whatever FTC_KERNELS says: these tests compare the two paths.
    return _path(_fast.compiled)


K = _fast.compiled


# ----------------------------------------------------------------------
# Which path runs
def test_ci_runs_with_the_kernels():
    # CI (.ci/run, CI=true) installs the package non-editable: the
    # extension must have been compiled there, else the suite would
    # silently test only the fallback.
    if os.environ.get("CI") == "true":
        assert _fast.built, "CI=true but finite_time_ctrl._kernels is missing"
    disabled = os.environ.get("FTC_KERNELS", "1") == "0"
    assert (_fast.kernels is not None) == (_fast.built and not disabled)


@pytest.mark.parametrize("value, selected", [("0", False), ("1", True)])
def test_FTC_KERNELS_selects_the_path_at_import(value, selected):
    code = (
        "import finite_time_ctrl._fast as f; "
        "print(f.kernels is not None, f.built)"
    )
    env = dict(os.environ, FTC_KERNELS=value)
    out = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    assert out == [str(selected and _fast.built), str(_fast.built)]


# ----------------------------------------------------------------------
# The control laws
@pytest.fixture(scope="module")
def arm6():
    return ftc.Robot(pin.buildSampleModelManipulator())


LAWS = {
    # a1 = 0.5: NumPy's `|e| ** 0.5` (0-d exponent) is sqrt, not pow.
    "FIDC-a1=0.5": lambda r: ftc.FIDC(r, Kp=50.0, Kd=25.0, a1=0.5),
    # a1 = 1/3 gives a2 = 0.5: the sqrt on the velocity error instead.
    "FIDC-a1=1/3": lambda r: ftc.FIDC(r, Kp=50.0, Kd=25.0, a1=1.0 / 3.0),
    "FIDC-a1=0.7": lambda r: ftc.FIDC(
        r, Kp=np.linspace(50, 40, r.nv), Kd=np.linspace(25, 20, r.nv), a1=0.7
    ),
    "IDC": lambda r: ftc.IDC(
        r, Kp=np.linspace(50, 40, r.nv), Kd=np.linspace(25, 20, r.nv)
    ),
    # gamma = 1.5: 2 - gamma = 0.5 as an array exponent, which NumPy
    # computes with pow, not sqrt; r = 0.5 takes the sqrt.
    "CTSM-r=0.5": lambda r: ftc.CTSM(
        r, beta=0.5, gamma=1.5, k1=25.0, k2=20.0, r=0.5
    ),
    "CTSM-r=0.2": lambda r: ftc.CTSM(
        r,
        beta=np.linspace(0.3, 0.6, r.nv),
        gamma=np.linspace(1.2, 1.8, r.nv),
        k1=25.0,
        k2=20.0,
        r=0.2,
    ),
}


def _random_inputs(rng, n, count):
    """Errors from 1e-12 to 10 in magnitude, some exactly zero."""
    for _ in range(count):
        q_d, v_d, a_d = rng.standard_normal((3, n))
        scale = 10.0 ** rng.uniform(-12, 1, (2, n))
        e, de = scale * rng.standard_normal((2, n))
        zero = rng.random((2, n)) < 0.1
        e[zero[0]], de[zero[1]] = 0.0, 0.0
        yield q_d + e, v_d + de, q_d, v_d, a_d


@needs_kernels
@pytest.mark.parametrize("law", list(LAWS))
def test_compiled_laws_give_the_numpy_bits(arm6, rng, law):
    ctrl = LAWS[law](arm6)
    for q, v, q_d, v_d, a_d in _random_inputs(rng, arm6.nv, 300):
        with compiled_path():
            compiled = ctrl.compute_torque(q, v, q_d, v_d, a_d).copy()
        with numpy_path():
            reference = ctrl.compute_torque(q, v, q_d, v_d, a_d)
        assert_same_bits(compiled, reference)


@pytest.mark.parametrize("law", list(LAWS))
def test_copied_controllers_give_the_same_torques(arm6, rng, law):
    # The compiled FIDC writes through views of one scratch buffer, which
    # pickle and deepcopy would copy as separate arrays: they are rebuilt.
    ctrl = LAWS[law](arm6)
    copies = [
        pickle.loads(pickle.dumps(ctrl)),
        copy.deepcopy(ctrl),
        copy.copy(ctrl),
    ]
    for q, v, q_d, v_d, a_d in _random_inputs(rng, arm6.nv, 20):
        want = ctrl.compute_torque(q, v, q_d, v_d, a_d).copy()
        for c in copies:
            assert_same_bits(c.compute_torque(q, v, q_d, v_d, a_d), want)


@needs_kernels
@pytest.mark.parametrize("law", ["FIDC-a1=0.7", "IDC", "CTSM-r=0.2"])
def test_inputs_the_kernel_cannot_read_take_the_numpy_path(arm6, rng, law):
    # Strided views (every other entry of a longer array) and integer
    # arrays are not contiguous float64 buffers: the kernel refuses them
    # and compute_torque runs the NumPy expression, same numbers.
    ctrl = LAWS[law](arm6)
    n = arm6.nv
    q, v, q_d, v_d, a_d = next(_random_inputs(rng, n, 1))
    with compiled_path():
        expected = ctrl.compute_torque(q, v, q_d, v_d, a_d).copy()
        _check_fallbacks(ctrl, n, (q, v, q_d, v_d, a_d), expected)


def _check_fallbacks(ctrl, n, state, expected):
    wide = np.empty((5, 2 * n))
    for row, x in zip(wide, state):
        row[::2] = x
    strided = [row[::2] for row in wide]
    assert not strided[0].flags.c_contiguous
    assert_same_bits(ctrl.compute_torque(*strided), expected)
    whole = [np.arange(n) - 2, np.arange(n) % 3, np.zeros(n, dtype=int)]
    with numpy_path():
        want = ctrl.compute_torque(*whole, np.ones(n), np.ones(n))
    assert_same_bits(ctrl.compute_torque(*whole, np.ones(n), np.ones(n)), want)


@needs_kernels
def test_kernels_refuse_wrong_buffers_with_a_clear_error():
    k = K
    x, out = np.ones(3), np.empty(3)
    with pytest.raises(ValueError, match="q_d has 2 entries; expected 3"):
        k.idc(x, np.ones(2), x, x, x, x, x, out)
    with pytest.raises(ValueError, match="Kp has 2 entries, which do not"):
        k.idc(x, x, x, x, x, np.ones(2), x, out)
    with pytest.raises(TypeError, match="v must be a float64 array"):
        k.idc(x, x, np.ones(3, dtype=np.int64), x, x, x, x, out)
    frozen = np.empty(3)
    frozen.flags.writeable = False
    with pytest.raises((ValueError, BufferError)):
        k.idc(x, x, x, x, x, x, x, frozen)
    with pytest.raises(TypeError, match="takes 8 arguments"):
        k.idc(x, x, x)
    bad_fd = lambda q, v, tau: np.zeros(2)  # noqa: E731
    with pytest.raises(ValueError, match="returned 2 entries; expected 3"):
        k.rk4_step(bad_fd, x, x, x, *(np.empty(3) for _ in range(6)), 1e-3)


@needs_kernels
@pytest.mark.parametrize(
    "law", ["FIDC-a1=0.5", "FIDC-a1=0.7", "IDC", "CTSM-r=0.2"]
)
def test_batched_compiled_laws_give_the_numpy_bits(arm6, rng, law):
    # Gains differ per member, so the kernel reads (N, nv) gains.
    n_members, n = 7, arm6.nv
    ctrls = [LAWS[law](arm6) for _ in range(n_members)]
    for i, c in enumerate(ctrls):
        for name in ("Kp", "Kd", "k1", "k2", "beta"):
            if hasattr(c, name):
                setattr(c, name, getattr(c, name) * (1.0 + 0.1 * i))
        if hasattr(c, "beta"):
            c._inv_beta_gamma = 1.0 / (c.beta * c.gamma)
    with compiled_path():
        compiled = _batched_torque(ctrls, 1)
    with numpy_path():
        reference = _batched_torque(ctrls, 1)
    for _ in range(20):
        rows = list(_random_inputs(rng, n, n_members))
        Q, V, QD, VD, AD = (np.array(x) for x in zip(*rows))
        with compiled_path():
            got = compiled(Q, V, QD, VD, AD, np.empty((n_members, n)))
            # ... and each member is its single controller's torque.
            for i, c in enumerate(ctrls):
                assert_same_bits(
                    got[i],
                    c.compute_torque(Q[i], V[i], QD[i], VD[i], AD[i]),
                )
        want = reference(Q, V, QD, VD, AD, np.empty((n_members, n)))
        assert_same_bits(got, want)


# ----------------------------------------------------------------------
# RK4 and the loop
PLANTS = {
    "sample_6dof": lambda: ftc.Robot(pin.buildSampleModelManipulator()),
    "sample_6dof_damped": lambda: ftc.Robot(
        pin.buildSampleModelManipulator(), damping=np.linspace(0.5, 0.1, 6)
    ),
    # Mimic joint: the 2x2 solve of robot._solve_spd, in C.
    "paper_2dof": lambda: ftc.load_robot("paper_2dof"),
    "paper_2dof_damped": lambda: ftc.Robot(
        ftc.load_robot("paper_2dof").model, damping=[0.3, 0.1]
    ),
}


@needs_kernels
@pytest.mark.parametrize("plant", list(PLANTS))
def test_compiled_rk4_step_gives_the_numpy_bits(rng, plant):
    with compiled_path():
        robot = PLANTS[plant]()
    with numpy_path():
        numpy_fd = PLANTS[plant]()._fd
    n, h = robot.nv, 1e-3
    fd = getattr(robot._fd, "mimic2_parts", None) or robot._fd
    assert isinstance(fd, tuple) == robot.has_mimic
    for _ in range(50):
        q, v, tau = rng.standard_normal((3, n))
        work = [np.empty(n) for _ in range(6)]
        vv = K.rk4_step(fd, q, v, tau, *work, h)
        q_ref, v_ref = _rk4_euclidean(robot, numpy_fd, q, v, tau, h)
        assert_same_bits(work[4], q_ref)
        assert_same_bits(work[5], v_ref)
        # The divergence check's sum of squares, summed in index order:
        # n roundings, so within n ulps of NumPy's dot.
        assert vv == pytest.approx(v_ref @ v_ref, rel=n * 2.3e-16)


def _case(plant, law):
    robot = PLANTS[plant]()
    n = robot.nv
    traj = PaperTrajectory(
        amplitude=np.linspace(1.0, 0.5, n),
        frequency=np.linspace(1.0, 2.5, n),
    )
    q0 = [2.0, -1.0] if n == 2 else np.linspace(0.4, -0.3, n)
    ctrl = {
        "FIDC": lambda: ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5),
        "IDC": lambda: ftc.IDC(robot, Kp=50.0, Kd=25.0),
        "CTSM": lambda: ftc.CTSM(
            robot, beta=0.5, gamma=1.5, k1=25.0, k2=20.0, r=0.2
        ),
        "CFPD+": lambda: ftc.CFPDPlus(robot, Kp=50.0, Kd=25.0, a1=0.5),
    }[law]()
    return robot, ctrl, traj, q0


@needs_kernels
@pytest.mark.parametrize("plant", list(PLANTS))
@pytest.mark.parametrize("law", ["FIDC", "IDC", "CTSM", "CFPD+"])
@pytest.mark.parametrize(
    "options",
    [{"substeps": 1}, {"substeps": 2}, {"substeps": 1, "saturate": True}],
    ids=["rk4", "2-substeps", "saturated"],
)
def test_compiled_rollouts_give_the_numpy_bits(plant, law, options):
    # 1 s: long enough for a finite-time law to amplify any last-bit
    # difference far above round-off (docs/performance.md).
    args = dict(t_final=1.0, dt=1e-3, **options)
    with compiled_path():
        robot, ctrl, traj, q0 = _case(plant, law)
        compiled = ftc.simulate(robot, ctrl, traj, q0, **args)
    with numpy_path():
        robot, ctrl, traj, q0 = _case(plant, law)
        reference = ftc.simulate(robot, ctrl, traj, q0, **args)
    for name in ("q", "v", "tau", "e", "de"):
        assert_same_bits(getattr(compiled, name), getattr(reference, name))
    if options.get("saturate"):
        np.testing.assert_array_equal(compiled.saturated, reference.saturated)


@needs_kernels
@pytest.mark.parametrize("plant", ["paper_2dof", "sample_6dof"])
def test_divergence_is_reported_alike(plant):
    def run():
        robot = PLANTS[plant]()
        ctrl = ftc.FIDC(robot, Kp=1e9, Kd=1e6, a1=0.5)
        q0 = [2.0, -1.0] if robot.nv == 2 else np.linspace(0.4, -0.3, 6)
        traj = PaperTrajectory(
            amplitude=np.ones(robot.nv), frequency=np.ones(robot.nv)
        )
        return ftc.simulate(
            robot, ctrl, traj, q0, t_final=1.0, dt=1e-2, throw=False
        )

    with compiled_path():
        compiled = run()
    with numpy_path():
        reference = run()
    assert not compiled.success and "diverged" in compiled.message
    assert compiled.message == reference.message
    assert_same_bits(compiled.q, reference.q)
    assert_same_bits(compiled.tau, reference.tau)


def _loop_args(fd, n=2, n_steps=5, substeps=1, torque=None):
    ref = np.zeros((n_steps + 1, n))
    Q, V, TAU = (np.zeros((n_steps + 1, n)) for _ in range(3))
    if torque is None:
        torque = lambda q, v, qd, vd, ad: np.zeros(n)  # noqa: E731
    work = [np.empty(n) for _ in range(4)]
    return (
        torque,
        fd,
        np.linalg.LinAlgError,
        ref,
        ref,
        ref,
        Q,
        V,
        TAU,
        *work,
        n_steps,
        substeps,
        1e-3,
        lambda x: np.ascontiguousarray(x, float),
    )


@needs_kernels
def test_loop_reports_a_failed_solve_and_propagates_other_errors():
    calls = []

    def fd(q, v, tau):
        calls.append(1)
        if len(calls) == 10:  # stage 2 of the step from sample 2
            raise np.linalg.LinAlgError("not positive definite")
        return np.zeros(2)

    assert K.run_loop(*_loop_args(fd)) == (3, 1)

    def crba(model, data, q):
        return np.array([[1.0, 2.0], [2.0, 1.0]])  # det < 0

    def nle(model, data, q, v):
        return np.zeros(2)

    parts = (crba, nle, None, None, None)
    assert K.run_loop(*_loop_args(parts)) == (1, 1)

    def broken(q, v, tau):
        raise RuntimeError("the plant is broken")

    with pytest.raises(RuntimeError, match="the plant is broken"):
        K.run_loop(*_loop_args(broken))


@needs_kernels
def test_loop_hands_each_sample_its_own_state_and_converts_torques():
    # A controller may keep the arrays it is given: each sample's are the
    # rollout's rows, never rewritten; a torque given as a list is
    # converted as TAU[k] = tau would.
    seen = []

    def torque(q, v, qd, vd, ad):
        seen.append(q)
        return [1.0, -1.0]

    def fd(q, v, tau):
        return np.asarray(tau) - v

    args = _loop_args(fd, torque=torque)
    assert K.run_loop(*args) == (6, 0)
    Q, TAU = args[6], args[8]
    np.testing.assert_array_equal(TAU, np.tile([1.0, -1.0], (6, 1)))
    assert len(seen) == 6
    for k, q in enumerate(seen):
        np.testing.assert_array_equal(q, Q[k])
    assert seen[-1][0] > seen[1][0] > 0.0  # the state moved forward
