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

from ._batch_kernels import (
    _batched_forward,
    _batched_torque,
    _euclidean_step,
    _rk4_lie_group,
)
from .controllers.base import Controller
from .exceptions import SettingError, ShapeError, SimulationError
from .limits import check_reference
from .robot import Robot
from .rollout import DIVERGENCE_REMEDY, Rollout
from .simulate import (
    _check_inputs,
    _divergence_message,
    _make_rollout,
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
        SettingError: If ``dt``, ``t_final``, ``substeps`` or ``n_threads``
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
        raise SettingError(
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
    step = _euclidean_step() if plant.is_euclidean else _rk4_lie_group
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
    # np.clip(tau, -limit, limit) costs 1.9 us on a 7-vector (it negates the
    # limit on every call); min(max(.)) with the bound made once, 0.6 us.
    lower = None if limit is None else -limit
    n_done = np.full(n, n_steps + 1)
    failures: dict[int, str] = {}
    TAU = np.empty((n, plant.nv))
    for k in range(n_steps + 1):
        tau = torque(Q, V, ref_q[k], ref_v[k], ref_a[k], TAU)
        if limit is not None:
            SAT[k] = np.abs(tau) > limit
            tau = np.minimum(np.maximum(tau, lower), limit)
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
