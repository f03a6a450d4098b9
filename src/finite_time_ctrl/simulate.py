r"""Sampled-data closed-loop simulation: ``simulate`` and ``simulate_batch``.

Both run the one loop of :mod:`finite_time_ctrl._loop` (or its compiled
twin): ``simulate`` is the batch of one. The controller side is a
:class:`~finite_time_ctrl.Pipeline` per member (sensor, estimator, law,
actuator); it runs at :math:`t_k = k\,dt` and its torque is held
(zero-order hold) over :math:`[t_k, t_{k+1})`, as with the sampling period
T of Section 5 of [SuZheng2011]_, while the plant steps over the period.
"""

from __future__ import annotations

import os

import numpy as np

from ._checks import real_array
from ._compiled_loop import choose as choose_engine
from ._groups import item_groups, pipeline_groups
from ._loop import run_loop
from ._memory import check_memory
from ._provenance import batch_settings, member_settings
from ._rollouts import member_rollout
from ._simulation_inputs import (
    as_plant,
    distinct,
    members,
    sampled,
    threads,
)
from ._simulation_inputs import record_every as check_record_every
from ._threads import using_threads
from .actuators import Saturation
from .exceptions import ShapeError, SimulationError
from .limits import check_reference
from .rollout import Rollout
from .trajectories.base import Trajectory

__all__ = ["as_plant", "simulate", "simulate_batch", "usable_cores"]


def simulate(
    plant,
    controller,
    trajectory: Trajectory,
    q0,
    v0=None,
    *,
    t_final: float,
    dt: float,
    sensor=None,
    estimator=None,
    actuator=None,
    disturbance=None,
    substeps: int | None = None,
    integrator=None,
    throw: bool = True,
    saturate: bool = False,
    check_limits: str | None = None,
    record_every: int = 1,
    max_memory: float | None = None,
    engine: str = "auto",
    dynamics: str = "generic",
) -> Rollout:
    """Simulate one sampled-data tracking loop.

    The loop of ``docs/simulation.md``: at each control instant the
    sensor measures the plant's state, the estimator estimates it, the law
    computes a torque, the actuator stages pass it on; the plant steps over
    the period under that torque plus the disturbance, both held.

    Args:
        plant: The simulated system: a :class:`~finite_time_ctrl.Robot`
            (simulated by a :class:`~finite_time_ctrl.plants.PinocchioPlant`
            with ``substeps`` and ``integrator``) or any
            :class:`~finite_time_ctrl.plants.Plant`. It may differ from
            the controller's robot (model mismatch).
        controller: The control law (a
            :class:`~finite_time_ctrl.Controller`), or a whole
            :class:`~finite_time_ctrl.Pipeline`.
        trajectory: The reference.
        q0: Initial configuration, shape (nq,).
        v0: Initial velocity, shape (nv,); zero if omitted.
        t_final: Duration [s], a positive multiple of ``dt``.
        dt: Control period [s], > 0.
        sensor: A :class:`~finite_time_ctrl.sensors.Sensor` or a sequence
            of them (applied in order); None: exact measurement.
        estimator: An :class:`~finite_time_ctrl.estimators.Estimator`;
            None: the law's own
            (:meth:`~finite_time_ctrl.Controller.default_estimator`), or
            the measurement itself.
        actuator: An :class:`~finite_time_ctrl.actuators.Actuator` or a
            sequence of them; None: the torque as computed.
        disturbance: A :class:`~finite_time_ctrl.disturbances.Disturbance`
            or a sequence of them (their torques add), acting in the plant.
        substeps: For a Robot plant: integrator steps per period, an
            integer >= 1, or None (enough for the plant's damping, see
            :class:`~finite_time_ctrl.plants.PinocchioPlant`).
        integrator: For a Robot plant: ``"rk4"`` (default),
            ``"midpoint"``, ``"euler"`` or an
            :class:`~finite_time_ctrl.integrators.Integrator`.
        throw: If True, a failed rollout raises :class:`SimulationError`
            (its ``rollout`` attribute holds the samples computed so far);
            if False the partial rollout is returned with ``success=False``.
        saturate: If True the torque is clipped to the plant's URDF effort
            limits before it is applied (a final
            :class:`~finite_time_ctrl.actuators.Saturation` stage; joints
            whose limit is 0, unset or infinite are not clipped);
            ``Rollout.tau`` is the applied torque and ``Rollout.saturated``
            marks the clipped samples.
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
            (:mod:`finite_time_ctrl.engine`) when it has a twin of every
            stage of the rollout, and NumPy otherwise; ``"numpy"`` forces
            the NumPy path (so does the environment variable
            ``FTC_ENGINE=numpy``); ``"cpp"`` requires the engine.
            ``Rollout.engine`` says which ran, and
            ``settings["engine_reason"]`` why NumPy did.
        dynamics: ``"generic"`` runs Pinocchio's generic algorithms;
            ``"codegen"`` runs on the engine the robot's dynamics compiled
            for its model (:mod:`finite_time_ctrl.codegen`: built and
            cached on first use, checked against generic Pinocchio), or,
            where they cannot be had or the rollout runs on NumPy, says so
            in one line and runs generic. ``Rollout.settings["dynamics"]``
            says which ran.

    Returns:
        The :class:`Rollout` of the ``t_final / dt + 1`` samples (fewer
        with ``record_every``).

    Raises:
        ShapeError: If ``q0``, ``v0``, the trajectory or a stage's robot do
            not match the plant's sizes.
        SettingError: If ``dt``, ``t_final``, ``substeps``,
            ``record_every`` or ``max_memory`` are invalid, ``q0``, ``v0``
            are not finite, a stage cannot run at ``dt``, the stages do not
            fit together, or the record would need more than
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
    batch = members(
        plant,
        controller,
        trajectory,
        q0[None],
        None if v0 is None else real_array(v0, "v0")[None],
        stages={
            "sensor": sensor,
            "estimator": estimator,
            "actuator": actuator,
        },
        disturbance=disturbance,
        t_final=t_final,
        dt=dt,
        substeps=substeps,
        integrator=integrator,
        single=True,
    )
    (rollout,) = _run(
        batch,
        saturate=saturate,
        check_limits=check_limits,
        n_threads=1,
        record_every=record_every,
        max_memory=max_memory,
        engine=engine,
        dynamics=dynamics,
        single=True,
    )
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
    sensor=None,
    estimator=None,
    actuator=None,
    disturbance=None,
    substeps: int | None = None,
    integrator=None,
    throw: bool = True,
    saturate: bool = False,
    check_limits: str | None = None,
    n_threads: int | None = None,
    record_every: int = 1,
    max_memory: float | None = None,
    engine: str = "auto",
    dynamics: str = "generic",
) -> list[Rollout]:
    r"""Simulate N sampled-data tracking loops of one plant in lockstep.

    Member ``i`` is the rollout ``simulate(plant, controller[i],
    trajectory[i], q0[i], v0[i], ...)``, computed for all members at once:
    one call of each stage and one plant step advance every member.
    Members may differ in initial state, law, stages and reference; they
    share the plant and ``dt``. Members whose pipelines share their stages
    and whose laws are of one class on one robot are stacked into one law
    (:meth:`~finite_time_ctrl.Controller.stack`); others run group by
    group. On NumPy, batching pays where Pinocchio's work per call is
    large against Python's overhead (a 7-DOF arm), little where the
    forward dynamics is solved member by member (mimic joints); on the
    engine, members run in parallel threads (docs/performance.md).

    Args:
        plant: A :class:`~finite_time_ctrl.Robot` or a
            :class:`~finite_time_ctrl.plants.Plant`, as in
            :func:`~finite_time_ctrl.simulate`.
        controller: One law or :class:`~finite_time_ctrl.Pipeline` for
            every member, or a sequence of N (members with their own
            stages are Pipelines).
        trajectory: One reference for every member, or a sequence of N.
        q0: Initial configurations, shape (N, nq), N >= 1.
        v0: Initial velocities, shape (N, nv); zero if omitted.
        t_final: Duration [s], a positive multiple of ``dt``.
        dt: Control period [s], > 0.
        sensor: As in :func:`~finite_time_ctrl.simulate`, for every
            member's law.
        estimator: As in :func:`~finite_time_ctrl.simulate`.
        actuator: As in :func:`~finite_time_ctrl.simulate`.
        disturbance: One disturbance for every member, or a sequence of N
            (each a disturbance or None).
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
        dynamics: As in :func:`~finite_time_ctrl.simulate`.
        n_threads: Threads, at most the members and the usable cores. On
            the engine, members are handed to the threads one at a time
            (a thread slowed by other work on its core takes fewer), and
            the default is every usable core. On the NumPy path they are
            the OpenMP threads of Pinocchio's batched calls, and the
            default is one: two OpenMP threads wait for each other on a
            busy machine (docs/performance.md).

    Returns:
        N :class:`Rollout` objects, in member order.

    Raises:
        ShapeError: If ``q0`` is not (N, nq) with N >= 1, ``v0`` not (N, nv),
            a sequence of controllers, trajectories or disturbances does
            not have length N, or a size does not match the plant.
        TypeError: If an argument is not a Plant, Controller, Pipeline,
            Trajectory or stage.
        SettingError: As :func:`~finite_time_ctrl.simulate`, and if
            ``n_threads`` is invalid.
        SimulationError: If a member fails and ``throw`` is True.
        TrajectoryError: If ``check_limits="error"`` and a reference leaves
            the limits.
    """
    batch = members(
        plant,
        controller,
        trajectory,
        q0,
        v0,
        stages={
            "sensor": sensor,
            "estimator": estimator,
            "actuator": actuator,
        },
        disturbance=disturbance,
        t_final=t_final,
        dt=dt,
        substeps=substeps,
        integrator=integrator,
        single=False,
    )
    rollouts = _run(
        batch,
        saturate=saturate,
        check_limits=check_limits,
        n_threads=n_threads,
        record_every=record_every,
        max_memory=max_memory,
        engine=engine,
        dynamics=dynamics,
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


def _run(
    batch,
    *,
    saturate,
    check_limits,
    n_threads,
    record_every,
    max_memory,
    engine,
    dynamics,
    single,
):
    """Run a checked batch on the engine or NumPy; return its Rollouts."""
    plant = batch.plant
    nq, nv, n = plant.nq, plant.nv, batch.q0.shape[0]
    # The plant's Robot names joints and gives the limits; a plant without
    # one borrows the controller's (same joints, nominal values).
    robot = getattr(plant, "robot", None) or batch.pipelines[0].robot
    pipelines = batch.pipelines
    if saturate:
        saturation = Saturation(robot)
        shared = {id(p): p.with_saturation(saturation) for p in pipelines}
        pipelines = [shared[id(p)] for p in pipelines]
        batch = batch._replace(pipelines=pipelines)
    # A saturation of the user's is recorded like saturate=True's.
    saturate = saturate or any(p.saturation is not None for p in pipelines)
    plan, reason = choose_engine(
        plant, pipelines, batch.disturbances, batch.dt, engine, dynamics
    )
    n_threads = threads(n_threads, n, plan is not None, usable_cores())
    record_every = check_record_every(record_every)
    check_memory(
        batch.n_steps, record_every, n, nq, nv, saturate, max_memory, single
    )
    reference = _reference(batch, nq, nv)
    if check_limits is not None:
        _check_reference_limits(
            robot,
            distinct(batch.trajectories),
            batch.n_steps,
            batch.dt,
            check_limits,
        )
    with (
        using_threads(n_threads),
        np.errstate(over="ignore", invalid="ignore"),
    ):
        # Divergence is detected and reported by joint and time; NumPy's
        # overflow warnings on the way there would only repeat it.
        if plan is None:
            result = run_loop(
                plant,
                pipeline_groups(pipelines),
                item_groups(batch.disturbances),
                reference,
                batch.q0.copy(),
                batch.v0.copy(),
                batch.n_steps,
                batch.dt,
                robot.velocity_names,
                record_every,
                saturate,
            )
        else:
            result = plan.run(
                reference,
                batch.q0,
                batch.v0,
                batch.n_steps,
                batch.dt,
                robot.velocity_names,
                record_every,
                n_threads,
            )
    shared = batch_settings(
        batch,
        plan=plan,
        reason=reason,
        saturate=saturate,
        record_every=record_every,
        robot=robot,
    )
    described: dict = {}
    size = None if single else {"size": n, "n_threads": n_threads}
    return [
        member_rollout(
            result,
            i,
            robot,
            batch.dt,
            member_settings(shared, batch, i, described=described, batch=size),
            single,
        )
        for i in range(n)
    ]


def _reference(batch, nq, nv):
    """Return the loop's ``reference(k0, k1, compact=False)``."""
    trajectories, dt = batch.trajectories, batch.dt
    unique = distinct(trajectories)

    def reference(k0, k1, compact=False):
        """Sampled references of instants k0..k1-1, each (k1 - k0, N, ·).

        With ``compact``, a reference every member shares is (k1 - k0, 1,
        ·) instead (the engine reads it once for all).
        """
        t = np.arange(k0, k1) * dt
        refs = {id(tr): sampled(tr, t, nq, nv) for tr in unique}
        if compact and len(unique) == 1:
            return tuple(x[:, None] for x in refs[id(unique[0])])
        return tuple(
            np.stack([refs[id(tr)][j] for tr in trajectories], axis=1)
            for j in range(3)
        )

    return reference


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
