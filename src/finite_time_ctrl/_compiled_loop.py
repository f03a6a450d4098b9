"""The loop on the compiled engine: what it can run, and how it runs it.

A rollout runs on the engine when the engine has a twin of every stage:
the plant is a :class:`~finite_time_ctrl.plants.PinocchioPlant` whose
integrator's class declares a name the engine has (RK4, midpoint,
semi-implicit Euler) and takes explicit steps (not the exponential RK4 of
stiff damping,
:meth:`~finite_time_ctrl.plants.PinocchioPlant.steps_exponentially`);
every member's pipeline measures exactly, estimates nothing, has no
actuator stage but a final saturation (the same for all); every law's
class itself declares an ``engine_name`` the engine has (a subclass that
may change the law does not inherit it), on one nominal robot; no
disturbance acts. Anything else runs on NumPy, and the reason is kept.

The engine runs :func:`finite_time_ctrl._loop.run_loop`'s loop in C++,
one chunk of control periods per call (at most
:data:`~finite_time_ctrl._loop.CHUNK`, and :data:`ROBOT_STEPS_PER_CALL`
over the members): Python samples the reference for the chunk, the engine
runs every member through it (in parallel threads without the GIL) and
writes the record. It returns the same
:class:`~finite_time_ctrl._loop.LoopResult`.
"""

from __future__ import annotations

import numpy as np

from ._loop import (
    CHUNK,
    STATE_BOUND,
    LoopResult,
    allocate_record,
    divergence_message,
    record_steps,
)
from .codegen import check_dynamics, kernels_or_none, say_once
from .engine import core, dynamics, law_gains, mode, why_unavailable
from .exceptions import SettingError
from .plants.pinocchio_plant import PinocchioPlant

_NOT_PD = "the plant's mass matrix stopped being positive definite"
#: Robot-steps per call of the engine (about a second of one core on a
#: 7-DOF arm): Python regains control between calls, so Ctrl-C and
#: SIGTERM stop a long batch within about a second.
ROBOT_STEPS_PER_CALL = 100_000


def integrator_name(integrator) -> str | None:
    """Return the name of an integrator's class if the class declares it.

    A subclass that may change the step, and does not declare a name of
    its own, has no twin.
    """
    return type(integrator).__dict__.get("name")


def why_not(plant, pipelines, disturbances, dt) -> str | None:
    """Return why the engine cannot run this rollout at period ``dt``.

    Returns:
        The reason, or None if the engine can run it.
    """
    if type(plant) is not PinocchioPlant:
        return f"the plant is a {type(plant).__name__}, not a PinocchioPlant"
    if core() is None:
        return f"the engine is not available: {why_unavailable()}"
    name = integrator_name(plant.integrator)
    if name not in core().integrator_names():
        return (
            f"the plant integrates with {plant.integrator!r}; the engine "
            f"has {', '.join(core().integrator_names())}"
        )
    if not plant.robot.fully_actuated:
        return (
            f"joints {', '.join(plant.robot.unactuated)} have no actuator; "
            f"the engine applies every torque"
        )
    if plant.steps_exponentially(dt):
        return (
            "the plant integrates its stiff damping and friction with "
            "exponential RK4 (dissipation="
            f"{plant.dissipation!r}); the engine has the explicit steps"
        )
    if any(d is not None for d in disturbances):
        return "a disturbance acts in the plant; the engine has none yet"
    laws = core().law_table()
    robot = pipelines[0].law.robot
    limits = set()
    for p in {id(p): p for p in pipelines}.values():
        for stage in (p.sensor, p.estimator):
            if not stage.is_identity:
                return (
                    f"the {stage.stage_kind} {type(stage).__name__} has no "
                    f"twin in the engine"
                )
        if p.actuator is not None:
            return (
                f"the actuator {type(p.actuator).__name__} has no twin in "
                f"the engine"
            )
        name = type(p.law).__dict__.get("engine_name")
        if name not in laws:
            return f"{type(p.law).__name__} has no C++ twin in the engine"
        if p.law.robot is not robot:
            return "the members' laws are built on different robots"
        limits.add(
            None if p.saturation is None else p.saturation.limit.tobytes()
        )
    if len(limits) > 1:
        return "the members do not share one saturation"
    return None


def choose(
    plant, pipelines, disturbances, dt, engine="auto", dynamics="generic"
):
    """Return ``(plan, reason)``: the engine's Plan, or None and why not.

    Args:
        plant: The plant.
        pipelines: Each member's pipeline.
        disturbances: Each member's disturbance, or None.
        dt: The control period [s].
        engine: ``"auto"``, ``"cpp"`` or ``"numpy"``.
        dynamics: ``"generic"`` or ``"codegen"``
            (:mod:`finite_time_ctrl.codegen`); compiled dynamics run on the
            engine only, and a NumPy rollout says so once.

    Raises:
        SettingError: If ``engine="cpp"`` and the engine cannot run it, or
            ``dynamics`` is not one of the two.
    """
    check_dynamics(dynamics)
    wanted = mode(engine)
    if wanted == "numpy":
        reason = "NumPy was asked for (engine='numpy' or FTC_ENGINE)"
    else:
        reason = why_not(plant, pipelines, disturbances, dt)
    if reason is not None and dynamics == "codegen":
        say_once(
            f"compiled dynamics run on the engine only, and this rollout "
            f"runs on NumPy ({reason}); running Pinocchio's generic "
            f"dynamics"
        )
    if wanted == "numpy":
        return None, reason
    if reason is None:
        return Plan(plant, pipelines, dynamics), None
    if wanted == "cpp":
        raise SettingError(
            f"engine='cpp' cannot run this rollout: {reason}; use "
            f"engine='auto' to fall back to NumPy"
        )
    return None, reason


class Plan:
    """A rollout the engine can run: the plant and each member's law."""

    #: The name ``Rollout.engine`` records.
    name = "cpp"

    def __init__(self, plant, pipelines, kind="generic"):
        """Translate the plant and the members' laws for the engine.

        Args:
            plant: The PinocchioPlant.
            pipelines: Each member's pipeline.
            kind: ``"generic"`` or ``"codegen"``: the dynamics of the law's
                and the plant's robots compiled for their models
                (:mod:`finite_time_ctrl.codegen`), where both can be had.
        """
        self.plant = plant
        self.integrator = integrator_name(plant.integrator)
        laws = [p.law for p in pipelines]
        law_robot = laws[0].robot
        law_kernels = plant_kernels = None
        if kind == "codegen":
            law_kernels = kernels_or_none(law_robot)
            plant_kernels = (
                law_kernels
                if plant.robot is law_robot
                else kernels_or_none(plant.robot)
            )
        #: The dynamics that ran, for ``Rollout.settings["dynamics"]``.
        self.dynamics = (
            "codegen"
            if law_kernels is not None and plant_kernels is not None
            else "generic"
        )
        if self.dynamics == "generic":
            law_kernels = plant_kernels = None
        self.law_dynamics = dynamics(law_robot, law_kernels)
        self.plant_dynamics = dynamics(plant.robot, plant_kernels)
        by_id = {id(c): c for c in laws}
        tables = {key: law_gains(c) for key, c in by_id.items()}  # once each
        self.members = core().members(
            self.plant_dynamics,
            [type(c).engine_name for c in laws],
            [tables[id(c)] for c in laws],
        )
        saturation = pipelines[0].saturation
        self.limit = (
            None
            if saturation is None
            else np.ascontiguousarray(saturation.limit, float)
        )

    def run(
        self,
        reference,
        q0,
        v0,
        n_steps,
        dt,
        names,
        record_every=1,
        n_threads=1,
    ):
        """Run the loop on the engine; return a LoopResult."""
        n, nq = q0.shape
        nv = v0.shape[1]
        limit = self.limit
        steps = record_steps(n_steps, record_every)
        rows = len(steps)
        Q, V, TAU, REF, SAT = allocate_record(
            rows, n, nq, nv, limit is not None, member_major=True
        )
        q = np.array(q0, dtype=float, order="C")
        v = np.array(v0, dtype=float, order="C")
        z = np.zeros((n, nv))
        alive = np.ones(n, dtype=np.uint8)
        n_done = np.full(n, rows, dtype=np.int64)
        last_step = np.full(n, n_steps, dtype=np.int64)
        fail_code = np.zeros(n, dtype=np.int8)
        fail_q = np.zeros((n, nq))
        fail_v = np.zeros((n, nv))
        substeps = self.plant.substeps(dt)
        run_chunk = core().run_chunk
        chunk = max(16, min(CHUNK, ROBOT_STEPS_PER_CALL // n))
        for k0 in range(0, n_steps + 1, chunk):
            k1 = min(k0 + chunk, n_steps + 1)
            ref_q, ref_v, ref_a = (
                np.ascontiguousarray(r) for r in reference(k0, k1, True)
            )
            run_chunk(
                self.law_dynamics,
                self.plant_dynamics,
                self.members,
                q,
                v,
                z,
                ref_q,
                ref_v,
                ref_a,
                k0,
                k1,
                n_steps,
                dt,
                substeps,
                self.integrator,
                limit,
                STATE_BOUND,
                record_every,
                Q,
                V,
                TAU,
                *REF,
                None if SAT is None else SAT.view(np.uint8),
                alive,
                n_done,
                last_step,
                fail_code,
                fail_q,
                fail_v,
                n_threads,
            )
            if not alive.any():
                break
        failures = {}
        for i in np.flatnonzero(fail_code).tolist():
            k = int(last_step[i])
            if fail_code[i] == 2:
                failures[i] = (
                    f"{_NOT_PD} between t={k * dt:.6g} s and "
                    f"t={(k + 1) * dt:.6g} s"
                )
            else:
                failures[i] = divergence_message(
                    fail_q[i], fail_v[i], (k + 1) * dt, names
                )
        return LoopResult(
            Q, V, TAU, REF, SAT, steps, n_done, last_step, failures
        )
