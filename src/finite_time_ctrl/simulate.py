r"""Sampled-data closed-loop simulation: ``simulate`` and ``simulate_batch``.

Both run the one loop of :mod:`finite_time_ctrl._loop`: ``simulate`` is
the batch of one. The controller runs at :math:`t_k = k\,dt` and its torque
is held (zero-order hold) over :math:`[t_k, t_{k+1})`, as with the sampling
period T of Section 5 of [SuZheng2011]_; the plant steps over the period.
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Sequence

import numpy as np

from ._checks import period_count, positive_number, real_array
from ._loop import run_loop
from ._members import batch_law
from ._memory import check_memory
from ._threads import using_threads
from .controllers.base import Controller
from .engine._plan import choose as choose_engine
from .exceptions import SettingError, ShapeError, SimulationError
from .limits import check_reference
from .plants import PinocchioPlant, Plant
from .robot import Robot
from .rollout import DIVERGENCE_REMEDY, Rollout
from .tracking import lost_tracking, may_be_lost
from .trajectories.base import Trajectory


def simulate(
    plant,
    controller: Controller,
    trajectory: Trajectory,
    q0,
    v0=None,
    *,
    t_final: float,
    dt: float,
    substeps: int | None = None,
    integrator=None,
    throw: bool = True,
    saturate: bool = False,
    check_limits: str | None = None,
    record_every: int = 1,
    max_memory: float | None = None,
    engine: str = "auto",
) -> Rollout:
    """Simulate one sampled-data tracking loop.

    Args:
        plant: The simulated system: a :class:`~finite_time_ctrl.Robot`
            (simulated by a :class:`~finite_time_ctrl.plants.PinocchioPlant`
            with ``substeps`` and ``integrator``) or any
            :class:`~finite_time_ctrl.plants.Plant`. It may differ from
            ``controller.robot`` (model mismatch).
        controller: The control law.
        trajectory: The reference.
        q0: Initial configuration, shape (nq,).
        v0: Initial velocity, shape (nv,); zero if omitted.
        t_final: Duration [s], a positive multiple of ``dt``.
        dt: Control period [s], > 0.
        substeps: For a Robot plant: integrator steps per period, an
            integer >= 1, or None (enough for the plant's damping, see
            :class:`~finite_time_ctrl.plants.PinocchioPlant`).
        integrator: For a Robot plant: ``"rk4"`` (default),
            ``"midpoint"``, ``"euler"`` or an
            :class:`~finite_time_ctrl.integrators.Integrator`.
        throw: If True, a failed rollout raises :class:`SimulationError`
            (its ``rollout`` attribute holds the samples computed so far);
            if False the partial rollout is returned with ``success=False``.
        saturate: If True the controller's torque is clipped to the plant's
            URDF effort limits before it is applied (joints whose limit is
            0, unset or infinite are not clipped); ``Rollout.tau`` is then
            the applied torque and ``Rollout.saturated`` marks the clipped
            samples.
        check_limits: ``None``, ``"warn"`` or ``"error"``: check the
            sampled reference against the plant's position and velocity
            limits first (:func:`~finite_time_ctrl.limits.check_limits`).
        record_every: Keep every ``record_every``-th control instant, and
            the last, in the Rollout (an integer >= 1; 1 keeps every
            period). The loop still runs every period; only the record is
            decimated, so a long rollout fits in memory. Metrics computed
            from a decimated Rollout see its samples only.
        max_memory: Largest memory the record may take [bytes]; default
            ``MAX_MEMORY`` of :mod:`finite_time_ctrl._memory` (2 GiB).
            Checked before anything is allocated.
        engine: ``"auto"`` runs the compiled engine
            (:mod:`finite_time_ctrl.engine`) when it knows every part of
            the rollout (a built-in law on a PinocchioPlant with a built-in
            integrator), and
            NumPy otherwise; ``"numpy"`` forces the NumPy path (so does
            the environment variable ``FTC_ENGINE=numpy``); ``"cpp"``
            requires the engine. ``Rollout.engine`` says which ran; both
            give the same numbers to 1e-12.

    Returns:
        The :class:`Rollout` of the ``t_final / dt + 1`` samples (fewer
        with ``record_every``).

    Raises:
        ShapeError: If ``q0``, ``v0``, the trajectory or the controller's
            robot do not match the plant's sizes.
        SettingError: If ``dt``, ``t_final``, ``substeps``,
            ``record_every`` or ``max_memory`` are invalid, ``q0``, ``v0``
            are not finite, or the record would need more than
            ``max_memory`` (the message gives the estimate and the
            options).
        SimulationError: If the rollout fails and ``throw`` is True.
        TrajectoryError: If ``check_limits="error"`` and the reference
            leaves the limits.
    """
    q0 = real_array(q0, "q0")
    if q0.ndim != 1:
        raise ShapeError(
            f"q0 has shape {q0.shape}; simulate takes one initial state "
            f"(nq,), simulate_batch a batch (N, nq)"
        )
    rollouts = _simulate(
        plant,
        controller,
        trajectory,
        q0[None],
        None if v0 is None else real_array(v0, "v0")[None],
        t_final=t_final,
        dt=dt,
        substeps=substeps,
        integrator=integrator,
        saturate=saturate,
        check_limits=check_limits,
        n_threads=1,
        record_every=record_every,
        max_memory=max_memory,
        engine=engine,
        single=True,
    )
    rollout = rollouts[0]
    if not rollout.success and throw:
        raise SimulationError(rollout.message, rollout)
    return rollout


def simulate_batch(
    plant,
    controller,
    trajectory,
    q0,
    v0=None,
    *,
    t_final: float,
    dt: float,
    substeps: int | None = None,
    integrator=None,
    throw: bool = True,
    saturate: bool = False,
    check_limits: str | None = None,
    n_threads: int | None = None,
    record_every: int = 1,
    max_memory: float | None = None,
    engine: str = "auto",
) -> list[Rollout]:
    r"""Simulate N sampled-data tracking loops of one plant in lockstep.

    Member ``i`` is the rollout ``simulate(plant, controller[i],
    trajectory[i], q0[i], v0[i], ...)``, computed for all members at once:
    one call of the law and one plant step advance every member. Members
    may differ in initial state, gains and reference; they share the plant
    and ``dt``. Controllers of one class on one robot are stacked into one
    law (:meth:`~finite_time_ctrl.Controller.stack`); others run group by
    group. Batching pays where Pinocchio's work per call is large against
    Python's overhead: on a 7-DOF arm a batch of 256 runs about 5x the
    robot-steps per second of one rollout after another; on the paper's
    2-DOF arm with its mimic rotor, whose forward dynamics is solved member
    by member, it gains little.

    Args:
        plant: A :class:`~finite_time_ctrl.Robot` or a
            :class:`~finite_time_ctrl.plants.Plant`, as in
            :func:`~finite_time_ctrl.simulate`.
        controller: One controller for every member, or a sequence of N.
        trajectory: One reference for every member, or a sequence of N.
        q0: Initial configurations, shape (N, nq), N >= 1.
        v0: Initial velocities, shape (N, nv); zero if omitted.
        t_final: Duration [s], a positive multiple of ``dt``.
        dt: Control period [s], > 0.
        substeps: As in :func:`~finite_time_ctrl.simulate`.
        integrator: As in :func:`~finite_time_ctrl.simulate`.
        throw: If True and a member fails, raise :class:`SimulationError`
            once the batch is done; its ``rollout`` attribute is the list
            of all N rollouts. If False, return them, the failed ones with
            ``success=False``. A failed member stops; the others run on.
        saturate: As in :func:`~finite_time_ctrl.simulate`, per member.
        check_limits: As in :func:`~finite_time_ctrl.simulate`, applied to
            every distinct reference.
        record_every: As in :func:`~finite_time_ctrl.simulate`.
        max_memory: As in :func:`~finite_time_ctrl.simulate`, for the
            whole batch.
        engine: As in :func:`~finite_time_ctrl.simulate`.
        n_threads: Threads, at most the members and the usable cores. On
            the engine, members are handed to the threads one at a time
            (a thread slowed by other work on its core takes fewer), and
            the default is every usable core. On the NumPy path they are
            the OpenMP threads of Pinocchio's batched calls, and the
            default is one: measured on a 2-core machine, a batch of 256
            Panda rollouts on 2 OpenMP threads fell from 171 000 to 22 000
            robot-steps/s whenever the machine was busy, while one thread
            held.

    Returns:
        N :class:`Rollout` objects, in member order.

    Raises:
        ShapeError: If ``q0`` is not (N, nq) with N >= 1, ``v0`` not (N, nv),
            a sequence of controllers or trajectories does not have length
            N, or a size does not match the plant.
        TypeError: If an argument is not a Plant, Controller or Trajectory.
        SettingError: If ``dt``, ``t_final``, ``substeps``, ``n_threads``,
            ``record_every`` or ``max_memory`` are invalid, or the record
            would need more than ``max_memory``.
        SimulationError: If a member fails and ``throw`` is True.
        TrajectoryError: If ``check_limits="error"`` and a reference leaves
            the limits.
    """
    rollouts = _simulate(
        plant,
        controller,
        trajectory,
        q0,
        v0,
        t_final=t_final,
        dt=dt,
        substeps=substeps,
        integrator=integrator,
        saturate=saturate,
        check_limits=check_limits,
        n_threads=n_threads,
        record_every=record_every,
        max_memory=max_memory,
        engine=engine,
        single=False,
    )
    failed = [i for i, ro in enumerate(rollouts) if not ro.success]
    if failed and throw:
        raise SimulationError(
            f"{len(failed)} of {len(rollouts)} members failed; member "
            f"{failed[0]}: {rollouts[failed[0]].message}",
            rollouts,
        )
    return rollouts


def usable_cores() -> int:
    """Return the number of cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def as_plant(plant, substeps=None, integrator=None):
    """Return ``plant`` as a Plant: a Robot is wrapped in a PinocchioPlant.

    Raises:
        TypeError: If ``plant`` is neither a Robot nor a Plant.
        SettingError: If ``substeps`` or ``integrator`` is given with a
            Plant (they configure the PinocchioPlant made from a Robot).
    """
    if isinstance(plant, Robot):
        return PinocchioPlant(plant, substeps, integrator=integrator or "rk4")
    if not isinstance(plant, Plant):
        raise TypeError(
            f"plant must be a finite_time_ctrl.Robot or a Plant (nq, nv and "
            f"step(q, v, tau, dt)); got {type(plant).__name__}"
        )
    if substeps is not None or integrator is not None:
        raise SettingError(
            "substeps and integrator configure the PinocchioPlant made from "
            "a Robot; set them on your plant instead"
        )
    return plant


def _simulate(
    plant,
    controller,
    trajectory,
    q0,
    v0,
    *,
    t_final,
    dt,
    substeps,
    integrator,
    saturate,
    check_limits,
    n_threads,
    record_every,
    max_memory,
    engine,
    single,
):
    """Check the inputs, run the loop, return the N rollouts."""
    plant = as_plant(plant, substeps, integrator)
    nq, nv = plant.nq, plant.nv
    Q0 = _initial_states(q0, nq, "q0", "nq", single)
    n = Q0.shape[0]
    if v0 is None:
        V0 = np.zeros((n, nv))
    else:
        V0 = _initial_states(v0, nv, "v0", "nv", single)
        if V0.shape[0] != n:
            raise ShapeError(
                f"v0 has {V0.shape[0]} rows but q0 has {n}: one initial "
                f"velocity per member, shape ({n}, {nv})"
            )
    controllers = _per_member(controller, Controller, n, "controller")
    trajectories = _per_member(trajectory, Trajectory, n, "trajectory")
    for c in _distinct(controllers):
        _check_sizes("the controller's robot", c.robot, plant)
    for tr in _distinct(trajectories):
        _check_sizes("the trajectory", tr, plant)
    dt = _positive_number(dt, "dt")
    t_final = _positive_number(t_final, "t_final")
    n_steps = period_count(t_final, dt)
    if n_steps < 1 or abs(n_steps * dt - t_final) > 1e-9 * t_final:
        raise SettingError(
            f"t_final must be a positive integer multiple of dt; got "
            f"t_final={t_final!r}, dt={dt!r} (ratio {t_final / dt:.6g})"
        )
    if n_threads is not None and (
        isinstance(n_threads, bool)
        or not isinstance(n_threads, numbers.Integral)
        or n_threads < 1
    ):
        raise SettingError(
            f"n_threads must be an integer >= 1 or None; got "
            f"n_threads={n_threads!r}"
        )
    # The one place that decides which loop runs: the engine's, when it
    # knows every part of the rollout, else NumPy's.
    plan = choose_engine(plant, controllers, dt, engine)
    if n_threads is None:
        n_threads = usable_cores() if plan is not None else 1
    n_threads = min(int(n_threads), n, usable_cores())
    record_every = _record_every(record_every)
    check_memory(
        n_steps, record_every, n, nq, nv, saturate, max_memory, single
    )
    # The plant's Robot names joints and gives the limits; a plant without
    # one borrows the controller's (same joints, nominal values).
    plant_robot = getattr(plant, "robot", None)
    robot = plant_robot or controllers[0].robot
    distinct = _distinct(trajectories)

    def reference(k0, k1, compact=False):
        """Sampled references of instants k0..k1-1, each (k1 - k0, N, ·).

        With ``compact``, a reference every member shares is (k1 - k0, 1,
        ·) instead (the engine reads it once for all).
        """
        t = np.arange(k0, k1) * dt
        refs = {id(tr): _sampled(tr, t, nq, nv) for tr in distinct}
        if compact and len(distinct) == 1:
            return tuple(x[:, None] for x in refs[id(distinct[0])])
        return tuple(
            np.stack([refs[id(tr)][j] for tr in trajectories], axis=1)
            for j in range(3)
        )

    if check_limits is not None:
        _check_reference_limits(robot, distinct, n_steps, dt, check_limits)
    limit = _saturation_limit(robot) if saturate else None
    with (
        using_threads(n_threads),
        np.errstate(over="ignore", invalid="ignore"),
    ):
        # Divergence is detected and reported by joint and time; NumPy's
        # overflow warnings on the way there would only repeat it.
        if plan is None:
            result = run_loop(
                plant,
                batch_law(controllers),
                reference,
                Q0.copy(),
                V0.copy(),
                n_steps,
                dt,
                limit,
                robot.velocity_names,
                record_every,
            )
        else:
            result = plan.run(
                reference,
                Q0,
                V0,
                n_steps,
                dt,
                limit,
                robot.velocity_names,
                record_every,
                n_threads,
            )
    settings = {
        "dt": dt,
        "t_final": n_steps * dt,
        "substeps": (
            plant.substeps(dt) if isinstance(plant, PinocchioPlant) else None
        ),
        "integrator": (
            plant.integrator.name
            if isinstance(plant, PinocchioPlant)
            else None
        ),
        # How the damping and friction were integrated: the mode asked for
        # and whether the periods were stepped exponentially.
        "dissipation": (
            {
                "mode": plant.dissipation,
                "exponential": plant.steps_exponentially(dt),
            }
            if isinstance(plant, PinocchioPlant)
            else None
        ),
        "saturate": bool(saturate),
        "record_every": record_every,
        "engine": "numpy" if plan is None else plan.name,
        "plant": repr(plant) if plant_robot is None else plant_robot.name,
        "plant_urdf": None
        if robot.urdf_path is None
        else str(robot.urdf_path),
        "plant_package_dirs": list(robot.package_dirs),
        # How to build the plant's robot again (ftc view reads it).
        "plant_load": robot.source,
        "joint_names": robot.joint_names,
    }
    # What made each member, described once per distinct object (a repr
    # of gains costs more than a short member's arrays).
    described = {
        id(x): repr(x) for x in _distinct([*controllers, *trajectories])
    }
    rollouts = []
    for i in range(n):
        member = dict(
            settings,
            q0=Q0[i].tolist(),
            v0=None if v0 is None else V0[i].tolist(),
            controller=type(controllers[i]).__name__,
            controller_repr=described[id(controllers[i])],
            trajectory=described[id(trajectories[i])],
        )
        if not single:
            member["batch"] = {"member": i, "size": n, "n_threads": n_threads}
        rollouts.append(_rollout(result, i, robot, dt, member, single))
    return rollouts


def _rollout(result, i, robot, dt, settings, single):
    """Return member ``i``'s Rollout from the loop's batch arrays."""
    k = int(result.n_done[i])
    q = np.ascontiguousarray(result.q[:k, i])
    v = np.ascontiguousarray(result.v[:k, i])
    q_d, v_d, a_d = (np.ascontiguousarray(r[:k, i]) for r in result.ref)
    steps = result.steps[:k].copy()
    steps[-1] = result.last_step[i]
    rollout = Rollout(
        t=steps * dt,
        q=q,
        v=v,
        tau=np.ascontiguousarray(result.tau[:k, i]),
        q_d=q_d,
        v_d=v_d,
        a_d=a_d,
        e=robot.difference(q_d, q).reshape(k, robot.nv),
        de=v - v_d,
        settings=settings,
    )
    if result.saturated is not None:
        rollout.saturated = np.ascontiguousarray(result.saturated[:k, i])
    member = "" if single else f"member {i}: "
    if i in result.failures:
        rollout.fail(f"{member}{result.failures[i]}; {DIVERGENCE_REMEDY}")
    elif not np.isfinite(rollout.tau).all():
        # The last torque is computed but never applied to the plant, so
        # the state check cannot see it; a success holds finite numbers.
        j = int(np.argmax(~np.isfinite(rollout.tau).all(axis=1)))
        rollout.fail(
            f"{member}the controller's torque at t={rollout.t[j]:.6g} s is "
            f"not finite ({rollout.tau[j].tolist()}); {DIVERGENCE_REMEDY}"
        )
    elif may_be_lost(rollout.e):
        # Finite but far from the reference (finite_time_ctrl.tracking).
        lost = lost_tracking(
            rollout.t,
            rollout.e,
            robot.difference(q_d[0], q_d).reshape(k, robot.nv),
            robot.velocity_names,
        )
        if lost is not None:
            rollout.lose(f"{member}{lost.message}")
    return rollout


def _sampled(trajectory, t, nq, nv):
    """Sample a trajectory, checking the shapes of what it returns."""
    out = trajectory.sample(t)
    for name, x, size in zip(("q", "v", "a"), out, (nq, nv, nv)):
        if np.shape(x) != (t.size, size):
            raise ShapeError(
                f"{trajectory!r}.sample(t) returned {name} of shape "
                f"{np.shape(x)} for {t.size} times; expected "
                f"({t.size}, {size})"
            )
    return out


def _distinct(items):
    return list({id(x): x for x in items}.values())


def _check_sizes(what, obj, plant):
    if (obj.nq, obj.nv) != (plant.nq, plant.nv):
        raise ShapeError(
            f"{what} has nq={obj.nq}, nv={obj.nv} but the plant has "
            f"nq={plant.nq}, nv={plant.nv}"
        )


def _positive_number(x, name):
    return positive_number(x, name, "[s]")


def _record_every(k) -> int:
    if isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 1:
        raise SettingError(
            f"record_every must be an integer >= 1 (1 keeps every period); "
            f"got record_every={k!r}"
        )
    return int(k)


def _check_reference_limits(robot, trajectories, n_steps, dt, action):
    """Check each reference against the limits, one chunk at a time.

    Chunks of ``2**16`` instants: a rollout that short is checked whole,
    as one message; a longer one is reported from its first chunk that
    leaves a limit.
    """
    size = 1 << 16
    for tr in trajectories:
        for k0 in range(0, n_steps + 1, size):
            t = np.arange(k0, min(k0 + size, n_steps + 1)) * dt
            if check_reference(robot, tr.sample(t), t, on_violation=action):
                break


def _initial_states(x, size, name, size_name, single):
    x = real_array(x, name)
    if x.ndim != 2 or x.shape[1] != size:
        shown = x[0].shape if single and x.ndim == 2 else x.shape
        want = f"({size},)" if single else f"(N, {size})"
        hint = (
            ""
            if single
            else (f"; for one rollout use simulate(), or {name}[None, :]")
        )
        raise ShapeError(
            f"{name} has shape {shown} but the plant has {size_name}={size}; "
            f"expected shape {want}{hint}"
        )
    if x.shape[0] == 0:
        raise ShapeError(
            f"{name} has shape {x.shape}: a batch needs at least one member "
            f"(N >= 1)"
        )
    if not np.all(np.isfinite(x)):
        row, col = np.argwhere(~np.isfinite(x))[0]
        where = f"{name}[{col}]" if single else f"{name}[{row}, {col}]"
        raise SettingError(
            f"{name} must be finite; got {where}={float(x[row, col])!r}"
        )
    return x


def _per_member(value, kind, n, name):
    plural = {"controller": "controllers", "trajectory": "trajectories"}[name]
    if isinstance(value, kind):
        return [value] * n
    if isinstance(value, Sequence) and not isinstance(value, str):
        items = list(value)
        if len(items) != n:
            raise ShapeError(
                f"{len(items)} {plural} for {n} members: give one {name} or "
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
        f"{name} must be a finite_time_ctrl {kind.__name__}; got "
        f"{type(value).__name__}"
    )


def _saturation_limit(robot):
    """Return the effort limits to clip to, inf where none is stated."""
    limit = robot.effort_limit
    # URDF exporters write effort="0" for "no limit given"; a zero limit
    # would hold the joint torque at zero.
    return np.where(np.isfinite(limit) & (limit > 0), limit, np.inf)
