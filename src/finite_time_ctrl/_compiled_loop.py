"""The loop on the compiled engine: what it can run, and how it runs it.

A rollout runs on the engine when the engine has a twin of every stage:
the plant is a :class:`~finite_time_ctrl.plants.PinocchioPlant` whose
integrator's class declares a name the engine has (RK4, midpoint,
semi-implicit Euler; the exponential RK4 of stiff dissipation is the
plant's own); every stage of every member's pipeline (sensors, estimator,
law, actuators, final saturation) and every disturbance is of a class
that itself declares an ``engine_name`` in the engine's tables (a
subclass that may change the stage does not inherit it; a chain whose
step is the chain's own is opened into its stages); the laws are on one
nominal robot, and every stage on it or on a robot whose joints are
plain coordinates. Anything else runs on NumPy, and the reason is kept.

Each twin reads its parameters by the names its table entry lists
(:func:`finite_time_ctrl.engine.parameters`): there are no codes and no
positions. A stage that draws random numbers (:class:`~finite_time_ctrl.
sensors.Noise`) draws them here, in NumPy, a chunk at a time, by its own
``draws``, for the very members that share its state in the NumPy loop
(:func:`finite_time_ctrl._groups.pipeline_groups`): both paths see the
same samples.

An estimator's twin is told what the NumPy pipeline tells the stage
(:meth:`~finite_time_ctrl.Pipeline.control`): the measurement of the
instant and the law's torque of the previous one, before the actuators,
none at the first instant; its estimate (with the disturbance ``w`` of an
observer that has one) is what the law reads.

The engine runs :func:`finite_time_ctrl._loop.run_loop`'s loop in C++,
one chunk of control periods per call (at most
:data:`~finite_time_ctrl._loop.CHUNK`, and :data:`ROBOT_STEPS_PER_CALL`
over the members): Python samples the reference and the draws for the
chunk, the engine runs every member through it (in parallel threads
without the GIL) and writes the record. It returns the same
:class:`~finite_time_ctrl._loop.LoopResult`.
"""

from __future__ import annotations

import numpy as np

from ._groups import pipeline_groups
from ._loop import (
    CHUNK,
    STATE_BOUND,
    LoopResult,
    allocate_record,
    divergence_message,
    record_steps,
)
from .actuators import ActuatorChain
from .codegen import check_dynamics, kernels_or_none, say_once
from .disturbances import DisturbanceSum
from .engine import core, dynamics, mode, parameters, why_unavailable
from .exceptions import SettingError
from .plants.pinocchio_plant import PinocchioPlant
from .sensors import SensorChain

_NOT_PD = "the plant's mass matrix stopped being positive definite"
#: Robot-steps per call of the engine (about a second of one core on a
#: 7-DOF arm): Python regains control between calls, so Ctrl-C and
#: SIGTERM stop a long batch within about a second.
ROBOT_STEPS_PER_CALL = 100_000
#: The chain of each stage kind and its step: a chain whose class keeps
#: that step is opened into its stages (SensorChain and Encoders,
#: ActuatorChain, DisturbanceSum).
_CHAINS = {
    "sensor": (SensorChain, "measure"),
    "actuator": (ActuatorChain, "apply"),
    "disturbance": (DisturbanceSum, "torque"),
}


def integrator_name(integrator) -> str | None:
    """Return the name of an integrator's class if the class declares it.

    A subclass that may change the step, and does not declare a name of
    its own, has no twin.
    """
    return type(integrator).__dict__.get("name")


def parts(stage, kind: str) -> list:
    """Return the stages ``stage`` runs, in order, chains opened.

    A chain (:data:`_CHAINS`) whose class does not override its step is
    the sequence of its stages; anything else is itself. None: no stage.

    Args:
        stage: A stage of the kind, or None.
        kind: ``"sensor"``, ``"actuator"`` or ``"disturbance"``.
    """
    if stage is None:
        return []
    chain, step = _CHAINS[kind]
    if isinstance(stage, chain) and getattr(type(stage), step) is getattr(
        chain, step
    ):
        return [s for part in stage.stages for s in parts(part, kind)]
    return [stage]


def why_not(plant, pipelines, disturbances, dt) -> str | None:
    """Return why the engine cannot run this rollout at period ``dt``.

    Returns:
        The reason, or None if the engine can run it.
    """
    reason = _plant_reason(plant, "the plant")
    if reason is not None:
        return reason
    return why_not_stages(pipelines, disturbances)


def why_not_stages(pipelines, disturbances=()) -> str | None:
    """Return why the engine has no twin of these members' stages, or None.

    The plant aside: what :func:`why_not` checks of the pipelines (every
    stage, the estimator, the law) and the disturbances.
    """
    if core() is None:
        return f"the engine is not available: {why_unavailable()}"
    robot = pipelines[0].law.robot
    for p in {id(p): p for p in pipelines}.values():
        if p.law.robot is not robot:
            return "the members' laws are built on different robots"
        for kind, stage in (
            ("sensor", p.sensor),
            ("actuator", p.actuator),
            ("actuator", p.saturation),
        ):
            for part in parts(stage, kind):
                reason = _stage_reason(part, kind, robot)
                if reason is not None:
                    return reason
        reason = _estimator_reason(p.estimator, robot)
        if reason is not None:
            return reason
        reason = _law_reason(p.law)
        if reason is not None:
            return reason
    for d in {id(d): d for d in disturbances if d is not None}.values():
        for part in parts(d, "disturbance"):
            reason = _stage_reason(part, "disturbance", robot)
            if reason is not None:
                return reason
    return None


def _plant_reason(plant, what) -> str | None:
    """Why the engine has no twin of a plant, or None."""
    if type(plant) is not PinocchioPlant:
        return f"{what} is a {type(plant).__name__}, not a PinocchioPlant"
    if core() is None:
        return f"the engine is not available: {why_unavailable()}"
    names = core().integrator_names()
    if integrator_name(plant.integrator) not in names:
        return (
            f"{what} integrates with {plant.integrator!r}; the engine has "
            f"{', '.join(n for n in names if n != 'exponential_rk4')}"
        )
    if not plant.robot.fully_actuated:
        return (
            f"joints {', '.join(plant.robot.unactuated)} of {what} have no "
            f"actuator; the engine applies every torque"
        )
    return None


def _stage_reason(stage, kind, robot) -> str | None:
    """Why the engine has no twin of a (non-chain) stage, or None."""
    if stage.is_identity:
        return None
    name = type(stage).__dict__.get("engine_name")
    entry = core().stage_table()[kind].get(name)
    if entry is None:
        return f"the {kind} {type(stage).__name__} has no twin in the engine"
    if stage.robot is not robot and not (
        stage.robot.is_euclidean and robot.is_euclidean
    ):
        # The twins move configurations with the law's robot: the same
        # arithmetic wherever configurations are plain coordinates.
        return (
            f"the {kind} {type(stage).__name__} is built on a robot other "
            f"than the law's, with joints on a manifold"
        )
    if entry["draws_per_joint"] and not callable(
        getattr(stage, "draws", None)
    ):
        return f"the {kind} {type(stage).__name__} has no draws to give"
    return None


def _estimator_reason(estimator, robot) -> str | None:
    """Why the engine has no twin of an estimator, or None.

    The identity needs none (both loops skip it). A twin runs the law's
    dynamics (an observer's commanded acceleration), so the estimator
    must be built on the law's robot itself.
    """
    reason = _stage_reason(estimator, "estimator", robot)
    if reason is None and not estimator.is_identity:
        if estimator.robot is not robot:
            return (
                f"the estimator {type(estimator).__name__} is built on a "
                f"robot other than the law's; its twin runs the law's "
                f"dynamics"
            )
    return reason


def _law_reason(law) -> str | None:
    """Why the engine has no twin of a law (or of what it builds on)."""
    laws = core().law_table()
    name = type(law).__dict__.get("engine_name")
    if name not in laws:
        return f"{type(law).__name__} has no C++ twin in the engine"
    for pname, kind, _ in laws[name]["parameters"]:
        value = getattr(law, pname)
        if kind == "law":
            reason = _law_reason(value)
            if reason is not None:
                return reason
            if not laws[type(value).engine_name]["computed_torque"]:
                return (
                    f"{type(law).__name__} wraps {type(value).__name__}, "
                    f"whose twin is not a computed-torque law"
                )
        elif kind == "plant":
            reason = _plant_reason(
                value, f"the model {type(law).__name__} predicts with"
            )
            if reason is not None:
                return reason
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
        return Plan(plant, pipelines, disturbances, dt, dynamics), None
    if wanted == "cpp":
        raise SettingError(
            f"engine='cpp' cannot run this rollout: {reason}; use "
            f"engine='auto' to fall back to NumPy"
        )
    return None, reason


def plant_description(plant, dt, kernels=None) -> dict:
    """Return a PinocchioPlant at period ``dt`` as the engine reads it.

    Its dynamics (on ``kernels`` compiled for its robot, if given), the
    name of the step a period takes (the integrator's, or the exponential
    RK4 where it steps exponentially) and its substeps.
    """
    return {
        "dynamics": dynamics(plant.robot, kernels),
        "integrator": plant.step_name(dt),
        "substeps": plant.substeps(dt),
    }


class Describer:
    """Describes members' stages to the engine, each law object once.

    Args:
        nv: The law's robot's velocity size.
        dt: The control period [s] (what a nested plant is described at).
    """

    def __init__(self, nv: int, dt: float):
        """Start with no law described and no draws (see the class)."""
        self.nv, self.dt = nv, dt
        self._laws, self._stages = core().law_table(), core().stage_table()
        self._described: dict[int, dict] = {}  # one description per law
        #: One entry per stage and group that draws: [stage, its state].
        self.feeds: list = []

    def law(self, c) -> dict:
        """Return a law's description (a wrapped law's or plant's nested)."""
        if id(c) not in self._described:
            name = type(c).__dict__["engine_name"]
            self._described[id(c)] = {
                "name": name,
                "parameters": parameters(
                    c, self._laws[name]["parameters"], self.nv, self._nested
                ),
            }
        return self._described[id(c)]

    def _nested(self, kind, value):
        if kind == "plant":
            return plant_description(value, self.dt)
        return self.law(value)

    def stage(self, s, kind: str) -> dict:
        """Return a (non-chain) stage's description."""
        name = type(s).__dict__["engine_name"]
        spec = self._stages[kind][name]
        return {
            "name": name,
            "parameters": parameters(
                s, spec["parameters"], self.nv, dt=self.dt
            ),
        }

    def sensors(self, sensor, n: int) -> list:
        """Return ``[(description, feed or None), ...]`` of a sensor stage.

        A stage that draws gets a feed (an entry of :attr:`feeds`) for
        the ``n`` members that share its state.
        """
        out = []
        for s in parts(sensor, "sensor"):
            if s.is_identity:
                continue
            described = self.stage(s, "sensor")
            feed = None
            if self._stages["sensor"][described["name"]]["draws_per_joint"]:
                feed = len(self.feeds)
                self.feeds.append([s, s.init_state(n)])
            out.append((described, feed))
        return out

    def member(self, pipeline, disturbance, sensors, row: int) -> dict:
        """Return one member's description.

        Args:
            pipeline: Its Pipeline.
            disturbance: Its disturbance stage, or None.
            sensors: Its group's :meth:`sensors`.
            row: Its row among the members of its group (in the draws).
        """
        p = pipeline
        return {
            "law": self.law(p.law),
            "sensors": [
                d if f is None else {**d, "draws": (f, row)}
                for d, f in sensors
            ],
            "estimator": None
            if p.estimator.is_identity
            else self.stage(p.estimator, "estimator"),
            "actuators": [
                self.stage(s, "actuator")
                for s in parts(p.actuator, "actuator")
            ],
            "saturation": None
            if p.saturation is None
            else np.ascontiguousarray(p.saturation.limit, float),
            "disturbances": [
                self.stage(s, "disturbance")
                for s in parts(disturbance, "disturbance")
            ],
        }


class Plan:
    """A rollout the engine can run: every member's twins, built once.

    Raises:
        ValueError: If the engine refuses a stage's parameters (naming the
            stage and the parameter).
    """

    #: The name ``Rollout.engine`` records.
    name = "cpp"

    def __init__(self, plant, pipelines, disturbances, dt, kind="generic"):
        """Describe each member's stages to the engine (see the class).

        ``kind`` is ``"generic"`` or ``"codegen"``: the dynamics of the
        law's and the plant's robots compiled for their models
        (:mod:`finite_time_ctrl.codegen`), where both can be had; a
        sampled-data law's own model of the plant stays generic.
        """
        robot = pipelines[0].law.robot
        law_kernels = plant_kernels = None
        if kind == "codegen":
            law_kernels = kernels_or_none(robot)
            plant_kernels = (
                law_kernels
                if plant.robot is robot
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
        describe = Describer(robot.nv, dt)
        #: One entry per stage and group that draws: [stage, its state].
        self.feeds = describe.feeds
        members = [None] * len(pipelines)
        for group in pipeline_groups(pipelines):
            rows = range(len(pipelines)) if group.rows is None else group.rows
            sensors = describe.sensors(group.item.sensor, len(rows))
            for r, i in enumerate(rows):
                members[int(i)] = describe.member(
                    pipelines[int(i)], disturbances[int(i)], sensors, r
                )
        self.plant = plant
        self.saturate = any(p.saturation is not None for p in pipelines)
        self.batch = core().Batch(
            dynamics(robot, law_kernels),
            plant_description(plant, dt, plant_kernels),
            dt,
            members,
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
        steps = record_steps(n_steps, record_every)
        rows = len(steps)
        Q, V, TAU, REF, SAT = allocate_record(
            rows, n, nq, nv, self.saturate, member_major=True
        )
        q = np.array(q0, dtype=float, order="C")
        v = np.array(v0, dtype=float, order="C")
        alive = np.ones(n, dtype=np.uint8)
        n_done = np.full(n, rows, dtype=np.int64)
        last_step = np.full(n, n_steps, dtype=np.int64)
        fail_code = np.zeros(n, dtype=np.int8)
        fail_q = np.zeros((n, nq))
        fail_v = np.zeros((n, nv))
        run_chunk = self.batch.run_chunk
        chunk = max(16, min(CHUNK, ROBOT_STEPS_PER_CALL // n))
        for k0 in range(0, n_steps + 1, chunk):
            k1 = min(k0 + chunk, n_steps + 1)
            ref_q, ref_v, ref_a = (
                np.ascontiguousarray(r) for r in reference(k0, k1, True)
            )
            draws = []
            for feed in self.feeds:
                z, feed[1] = feed[0].draws(feed[1], k1 - k0)
                draws.append(np.ascontiguousarray(z))
            run_chunk(
                q,
                v,
                ref_q,
                ref_v,
                ref_a,
                draws,
                k0,
                k1,
                n_steps,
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
