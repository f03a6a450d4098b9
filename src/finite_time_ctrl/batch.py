r"""Many closed loops in lockstep: ``simulate_batch``.

Gain sweeps and Monte-Carlo studies run thousands of rollouts of one robot.
Run one after another, each step of each rollout pays Python's and NumPy's
per-call overhead, which on a 7-DOF arm costs more than the dynamics. In
lockstep, one NumPy call advances every member, and Pinocchio's
``rneaInParallel`` / ``abaInParallel`` (OpenMP, one ``pin.Data`` per
thread from a ``pin.ModelPool``) run the dynamics of all members in one
call from Python.

Every member repeats :func:`~finite_time_ctrl.simulate` with the same
inputs operation for operation, so the two agree bit for bit where
Pinocchio's batched and single calls do (they do on pin 4.1: ABA in the
world convention, the one the single path uses, and RNEA); the tests hold
them to 1e-12.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from numpy import copysign, fabs

from .controllers import CTSM, FIDC, IDC
from .controllers.base import Controller
from .exceptions import ShapeError, SimulationError
from .limits import check_reference
from .robot import Robot
from .rollout import DIVERGENCE_REMEDY, Rollout
from .simulate import (
    _check_inputs,
    _divergence_message,
    _make_rollout,
    _rk4_constants,
    _saturation_limit,
)
from .trajectories.base import Reference, Trajectory


def default_threads(n_members: int) -> int:
    """Return the default thread count: one per usable core, at most N.

    Args:
        n_members: Batch size N.
    """
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, n_members))


def simulate_batch(
    plant: Robot,
    controller,
    trajectory,
    q0,
    v0=None,
    *,
    t_final: float,
    dt: float,
    substeps: int = 1,
    throw: bool = True,
    saturate: bool = False,
    check_limits: str | None = None,
    n_threads: int | None = None,
) -> list[Rollout]:
    r"""Simulate N sampled-data tracking loops of one plant in lockstep.

    Member ``i`` is the rollout ``simulate(plant, controller[i],
    trajectory[i], q0[i], v0[i], t_final=t_final, dt=dt,
    substeps=substeps)``: the same zero-order hold at :math:`t_k = k\,dt`
    and the same RK4 (see :func:`~finite_time_ctrl.simulate`), computed for
    all members at once. The members may differ in initial state, gains
    and reference; they share the plant and ``dt``.

    The torque is one vectorised law plus one ``rneaInParallel`` call when
    every member's controller is an :class:`FIDC`, :class:`IDC` or
    :class:`CTSM` of the same class, on the same nominal ``Robot`` (which
    has nq == nv) and with the same exponents (the gains may differ);
    otherwise each member's :meth:`~Controller.compute_torque` is called
    in turn (any controller, including :class:`CFPDPlus` and your own).
    The plant's forward dynamics is one ``abaInParallel`` call per RK4
    stage; a plant with mimic joints, which ABA refuses, is solved member
    by member.

    Args:
        plant: The simulated robot.
        controller: One controller for every member, or a sequence of N.
        trajectory: One reference for every member, or a sequence of N.
        q0: Initial configurations, shape (N, nq), N >= 1.
        v0: Initial velocities, shape (N, nv); zero if omitted.
        t_final: Duration [s], a positive multiple of ``dt``.
        dt: Control period [s], > 0.
        substeps: RK4 steps per control period, an integer >= 1.
        throw: If True and a member diverges, raise
            :class:`SimulationError` once the batch is done; its
            ``rollout`` attribute is the list of all N rollouts. If False,
            return them, the failed ones with ``success=False``. A failed
            member stops; the others run on.
        saturate: As in :func:`~finite_time_ctrl.simulate`: clip every
            member's torque to the plant's URDF effort limits; each
            ``Rollout.saturated`` marks its clipped samples.
        check_limits: As in :func:`~finite_time_ctrl.simulate`: ``None``,
            ``"warn"`` or ``"error"``, applied to every distinct reference.
        n_threads: OpenMP threads for Pinocchio's batched calls; defaults
            to :func:`default_threads` (the usable cores, at most N).

    Returns:
        N :class:`Rollout` objects, in member order.

    Raises:
        ShapeError: If ``q0`` is not (N, nq) with N >= 1, ``v0`` not (N, nv),
            a sequence of controllers or trajectories does not have length
            N, or a size does not match the plant.
        TypeError: If an argument is not a Robot, Controller or Trajectory.
        ValueError: If ``dt``, ``t_final``, ``substeps`` or ``n_threads``
            are invalid.
        SimulationError: If a member diverges and ``throw`` is True.
        TrajectoryError: If ``check_limits="error"`` and a reference leaves
            the limits.
    """
    if not isinstance(plant, Robot):
        raise TypeError(
            f"plant must be a finite_time_ctrl.Robot; got "
            f"{type(plant).__name__} (use finite_time_ctrl.load_robot)"
        )
    Q0 = _initial_states(q0, plant.nq, "q0", "nq")
    n = Q0.shape[0]
    if v0 is None:
        V0 = np.zeros((n, plant.nv))
    else:
        V0 = _initial_states(v0, plant.nv, "v0", "nv")
        if V0.shape[0] != n:
            raise ShapeError(
                f"v0 has {V0.shape[0]} rows but q0 has {n}: one initial "
                f"velocity per member, shape ({n}, {plant.nv})"
            )
    controllers = _per_member(controller, Controller, n, "controller")
    trajectories = _per_member(trajectory, Trajectory, n, "trajectory")
    n_steps = 0
    for c in {id(c): c for c in controllers}.values():
        n_steps = _check_inputs(
            plant, c, trajectories[0], t_final, dt, substeps
        )
    for tr in {id(tr): tr for tr in trajectories}.values():
        _check_inputs(plant, controllers[0], tr, t_final, dt, substeps)
    if n_threads is None:
        n_threads = default_threads(n)
    elif (
        isinstance(n_threads, bool)
        or not isinstance(n_threads, int)
        or n_threads < 1
    ):
        raise ValueError(
            f"n_threads must be an integer >= 1; got n_threads={n_threads!r}"
        )

    t = np.arange(n_steps + 1) * dt
    refs = _references(trajectories, t)
    if check_limits is not None:
        for ref in {id(r): r for r in refs}.values():
            check_reference(plant, ref, t, on_violation=check_limits)
    limit = _saturation_limit(plant) if saturate else None
    SAT = (
        np.zeros((n_steps + 1, n, plant.nv), dtype=bool) if saturate else None
    )
    # Time-major batch arrays: [k] is the (N, ·) slice of step k.
    ref_q = np.stack([r.q for r in refs], axis=1)
    ref_v = np.stack([r.v for r in refs], axis=1)
    ref_a = np.stack([r.a for r in refs], axis=1)
    QS = np.empty((n_steps + 1, n, plant.nq))
    VS = np.empty((n_steps + 1, n, plant.nv))
    TAUS = np.empty((n_steps + 1, n, plant.nv))
    torque = _batched_torque(controllers, n_threads)
    fd = _batched_forward(plant, n, n_threads)
    step = _rk4_euclidean if plant.is_euclidean else _rk4_lie_group
    with np.errstate(over="ignore", invalid="ignore"):
        n_done, failures = _lockstep_loop(
            plant,
            torque,
            step,
            fd,
            Q0.copy(),
            V0.copy(),
            (ref_q, ref_v, ref_a),
            QS,
            VS,
            TAUS,
            n_steps,
            substeps,
            dt,
            limit,
            SAT,
        )

    rollouts = []
    for i in range(n):
        ro = _make_rollout(
            plant,
            controllers[i],
            trajectories[i],
            t,
            Reference(ref_q[:, i], ref_v[:, i], ref_a[:, i]),
            np.ascontiguousarray(QS[:, i]),
            np.ascontiguousarray(VS[:, i]),
            np.ascontiguousarray(TAUS[:, i]),
            int(n_done[i]),
            settings={
                "dt": float(dt),
                "substeps": int(substeps),
                "t_final": float(n_steps * dt),
                "q0": Q0[i].tolist(),
                "v0": None if v0 is None else V0[i].tolist(),
                "saturate": bool(saturate),
                "batch": {"member": i, "size": n, "n_threads": n_threads},
            },
        )
        if SAT is not None:
            ro.saturated = np.ascontiguousarray(SAT[: int(n_done[i]), i])
        if i in failures:
            ro.success = False
            ro.status = 1
            ro.message = f"{failures[i]}; {DIVERGENCE_REMEDY}"
        rollouts.append(ro)
    if failures and throw:
        first = min(failures)
        raise SimulationError(
            f"{len(failures)} of {n} members failed; member {first}: "
            f"{rollouts[first].message}",
            rollouts,
        )
    return rollouts


def _initial_states(x, size, name, size_name):
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] != size:
        raise ShapeError(
            f"{name} has shape {x.shape} but a batch of the plant's initial "
            f"states has shape (N, {size}) ({size_name}={size}); for one "
            f"rollout use simulate(), or {name}[None, :]"
        )
    if x.shape[0] == 0:
        raise ShapeError(
            f"{name} has shape {x.shape}: a batch needs at least one member "
            f"(N >= 1)"
        )
    return x


def _per_member(value, kind, n, name):
    if isinstance(value, kind):
        return [value] * n
    if isinstance(value, Sequence) and not isinstance(value, str):
        items = list(value)
        if len(items) != n:
            raise ShapeError(
                f"{len(items)} {name}s for {n} members: give one {name} or "
                f"a sequence of N={n}"
            )
        for i, item in enumerate(items):
            if not isinstance(item, kind):
                raise TypeError(
                    f"{name}[{i}] must be a finite_time_ctrl "
                    f"{kind.__name__}; got {type(item).__name__}"
                )
        return items
    raise TypeError(
        f"{name} must be a finite_time_ctrl {kind.__name__} or a sequence "
        f"of N={n} of them; got {type(value).__name__}"
    )


def _references(trajectories, t):
    cache = {}
    out = []
    for tr in trajectories:
        if id(tr) not in cache:
            cache[id(tr)] = tr.sample(t)
        out.append(cache[id(tr)])
    return out


# ----------------------------------------------------------------------
# Torque: one vectorised law for FIDC, IDC, CTSM; member by member else.
def _same(values):
    first = values[0]
    return all(np.array_equal(first, x) for x in values[1:])


def _stack(values):
    """A gain shared by all members stays (nv,); else stack to (N, nv)."""
    return values[0] if _same(values) else np.stack(values)


def _batched_torque(controllers, n_threads):
    """Return ``torque(Q, V, QD, VD, AD, out) -> (N, nv)`` for the batch."""
    c0 = controllers[0]
    kind = type(c0)
    robot = c0.robot
    uniform = (
        kind in (FIDC, IDC, CTSM)
        and all(type(c) is kind and c.robot is robot for c in controllers)
        and robot.is_euclidean
    )
    if uniform and kind is FIDC:
        uniform = _same([c.a1 for c in controllers]) and _same(
            [c.a2 for c in controllers]
        )
    if uniform and kind is CTSM:
        uniform = _same([c.gamma for c in controllers]) and _same(
            [c.r for c in controllers]
        )
    if not uniform:
        return _member_torque(controllers)

    model = robot.model
    pool = pin.ModelPool(model, n_threads)
    rnea = pin.rneaInParallel
    damped = robot._has_damping
    D = robot.damping

    def finish(Q, V, A, out):
        # One RNEA per member, Eq. (1) with a_cmd, then + D v.
        rnea(n_threads, pool, Q.T, V.T, A.T, out.T)
        if damped:
            out += D * V
        return out

    # Each law repeats its controller's compute_torque operation for
    # operation (controllers/fidc.py, idc.py, ctsm.py), on (N, nv) arrays.
    if kind is FIDC:
        Kp = _stack([c.Kp for c in controllers])
        Kd = _stack([c.Kd for c in controllers])
        a1, a2 = c0._a1, c0._a2

        def fidc(Q, V, QD, VD, AD, out):
            E = Q - QD
            dE = V - VD
            A = (
                AD
                - copysign(Kp * fabs(E) ** a1, E)
                - copysign(Kd * fabs(dE) ** a2, dE)
            )
            return finish(Q, V, A, out)

        return fidc
    if kind is IDC:
        Kp = _stack([c.Kp for c in controllers])
        Kd = _stack([c.Kd for c in controllers])

        def idc(Q, V, QD, VD, AD, out):
            A = AD - Kp * (Q - QD) - Kd * (V - VD)
            return finish(Q, V, A, out)

        return idc
    beta = _stack([c.beta for c in controllers])
    k1 = _stack([c.k1 for c in controllers])
    k2 = _stack([c.k2 for c in controllers])
    ibg = _stack([c._inv_beta_gamma for c in controllers])
    gamma, tmg, r = c0.gamma, c0._two_minus_gamma, c0._r

    def ctsm(Q, V, QD, VD, AD, out):
        E = Q - QD
        dE = V - VD
        adE = fabs(dE)
        S = E + copysign(beta * adE**gamma, dE)
        A = AD - (
            copysign(ibg * adE**tmg, dE)
            + k1 * S
            + copysign(k2 * fabs(S) ** r, S)
        )
        return finish(Q, V, A, out)

    return ctsm


def _member_torque(controllers):
    laws = [c.compute_torque for c in controllers]

    def member_torque(Q, V, QD, VD, AD, out):
        for i, law in enumerate(laws):
            out[i] = law(Q[i], V[i], QD[i], VD[i], AD[i])
        return out

    return member_torque


# ----------------------------------------------------------------------
# Plant: one abaInParallel per RK4 stage, or member by member for mimics.
def _batched_forward(plant, n, n_threads):
    """Return ``fd(Q, V, TAU) -> (N, nv)`` and the failed members.

    The function returns ``(A, bad)`` with ``bad`` a list of members whose
    mass matrix is not positive definite (only for mimic plants).
    """
    if plant.has_mimic and plant.nv == 2:
        return _mimic_2dof_forward(plant)
    if plant.has_mimic:
        single = plant._fd
        nv = plant.nv

        def fd_members(Q, V, TAU):
            A = np.zeros((Q.shape[0], nv))
            bad = []
            for i in range(Q.shape[0]):
                try:
                    A[i] = single(Q[i], V[i], TAU[i])
                except np.linalg.LinAlgError:
                    bad.append(i)
            return A, bad

        return fd_members
    pool = pin.ModelPool(plant.model, n_threads)
    aba = pin.abaInParallel
    damped = plant._has_damping
    D = plant.damping
    no_failure: list[int] = []

    def fd(Q, V, TAU):
        A = np.empty(V.shape)
        if damped:
            TAU = TAU - D * V
        aba(n_threads, pool, Q.T, V.T, TAU.T, A.T)
        return A, no_failure

    return fd


def _mimic_2dof_forward(plant):
    """Forward dynamics of N members of a 2-DOF mimic plant.

    CRBA and the nonlinear effects member by member (ABA refuses mimic
    joints and has no batched twin for them), then the closed-form 2x2
    solve of ``robot._solve_spd`` on all members at once: the same
    floating-point operations in the same order, so the same bits.
    """
    model, data = plant.model, plant.data
    nle = pin.nonLinearEffects
    if plant._crba_upper_only:

        def crba(model, data, q):
            return plant._crba(q)
    else:
        crba = pin.crba
    damped = plant._has_damping
    D = plant.damping

    def fd_mimic_2dof(Q, V, TAU):
        n = Q.shape[0]
        M = np.empty((n, 2, 2))
        H = np.empty((n, 2))
        for i in range(n):
            M[i] = crba(model, data, Q[i])
            H[i] = nle(model, data, Q[i], V[i])
        B = TAU - D * V - H if damped else TAU - H
        m00, m01, m10, m11 = M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1]
        det = m00 * m11 - m01 * m10
        ok = (m00 > 0.0) & (det > 0.0)
        det = np.where(ok, det, 1.0)
        b0, b1 = B[:, 0], B[:, 1]
        A = np.empty((n, 2))
        A[:, 0] = (m11 * b0 - m01 * b1) / det
        A[:, 1] = (m00 * b1 - m10 * b0) / det
        if ok.all():
            return A, []
        bad = np.flatnonzero(~ok).tolist()
        A[bad] = 0.0
        return A, bad

    return fd_mimic_2dof


def _rk4_euclidean(plant, fd, q, v, tau, h):
    """Simulate's ``_rk4_euclidean`` on (N, n) arrays, op for op."""
    hh, h, h6, two = _rk4_constants(h)
    a1, b1 = fd(q, v, tau)
    v2 = v + hh * a1
    a2, b2 = fd(q + hh * v, v2, tau)
    v3 = v + hh * a2
    a3, b3 = fd(q + hh * v2, v3, tau)
    v4 = v + h * a3
    a4, b4 = fd(q + h * v3, v4, tau)
    q_next = q + h6 * (v + two * (v2 + v3) + v4)
    v_next = v + h6 * (a1 + two * (a2 + a3) + a4)
    return q_next, v_next, b1 + b2 + b3 + b4


def _rk4_lie_group(plant, fd, q, v, tau, h):
    """Simulate's ``_rk4_lie_group`` on (N, ·) arrays, op for op."""
    model, integrate = plant.model, pin.integrate

    def step(Q, DV):
        return np.array([integrate(model, x, d) for x, d in zip(Q, DV)])

    hh, h, h6, two = _rk4_constants(h)
    a1, b1 = fd(q, v, tau)
    v2 = v + hh * a1
    a2, b2 = fd(step(q, hh * v), v2, tau)
    v3 = v + hh * a2
    a3, b3 = fd(step(q, hh * v2), v3, tau)
    v4 = v + h * a3
    a4, b4 = fd(step(q, h * v3), v4, tau)
    q_next = step(q, h6 * (v + two * (v2 + v3) + v4))
    v_next = v + h6 * (a1 + two * (a2 + a3) + a4)
    return q_next, v_next, b1 + b2 + b3 + b4


# ----------------------------------------------------------------------
def _lockstep_loop(
    plant,
    torque,
    step,
    fd,
    Q,
    V,
    ref,
    QS,
    VS,
    TAUS,
    n_steps,
    substeps,
    dt,
    limit=None,
    SAT=None,
):
    """Run the batch; return (samples done per member, {member: failure}).

    The structure of simulate's ``_loop``, on (N, ·) arrays, including the
    torque clip to ``limit`` (nv,) recorded in ``SAT`` (N+1, N, nv). A
    failed member is frozen at its last stored state, so that it keeps the
    batch arithmetic finite; its later samples are discarded.
    """
    n = Q.shape[0]
    h = dt / substeps
    ref_q, ref_v, ref_a = ref
    n_done = np.full(n, n_steps + 1)
    failures: dict[int, str] = {}
    TAU = np.empty((n, plant.nv))
    for k in range(n_steps + 1):
        tau = torque(Q, V, ref_q[k], ref_v[k], ref_a[k], TAU)
        if limit is not None:
            SAT[k] = np.abs(tau) > limit
            tau = np.clip(tau, -limit, limit)
        QS[k] = Q
        VS[k] = V
        TAUS[k] = tau
        if k == n_steps:
            break
        q, v = Q, V
        bad: list[int] = []
        for _ in range(substeps):
            q, v, b = step(plant, fd, q, v, tau, h)
            bad += b
        for i in sorted(set(bad) - failures.keys()):
            failures[i] = (
                f"member {i}: the plant's mass matrix stopped being "
                f"positive definite between t={k * dt:.6g} s and "
                f"t={(k + 1) * dt:.6g} s"
            )
            n_done[i] = k + 1
        if not math.isfinite(np.vdot(v, v)):
            rows = np.flatnonzero(~np.isfinite(np.einsum("ij,ij->i", v, v)))
            for i in rows.tolist():
                if i not in failures:
                    failures[i] = f"member {i}: " + _divergence_message(
                        plant, q[i], v[i], (k + 1) * dt
                    )
                    n_done[i] = k + 1
        if failures:
            dead = list(failures)
            q[dead] = QS[n_done[dead] - 1, dead]
            v[dead] = VS[n_done[dead] - 1, dead]
        Q, V = q, v
    return n_done, failures
