"""Build a member's objects in the worker: plant, controller, reference.

Robots are rebuilt from the study's load recipe once per worker thread
(a Pinocchio model with mimic joints cannot be pickled in pin 4.1) and
the plant variants (payload, mass scale) once per plant key.
"""

from __future__ import annotations

import pickle
import threading

import numpy as np

from .. import registry, stage_specs
from ..disturbances import DisturbanceSum
from ..exceptions import SettingError
from ..mismatch import perturbed
from ..pipeline import Pipeline
from ..plants import PinocchioPlant
from ..robot import Robot
from ..tip_frame import tip_frame
from ..trajectories import PaperTrajectory, Quintic, Sinusoid
from .conditions import KINDS, member_seed

_CACHE = threading.local()


def nominal_robot(study) -> Robot:
    """Return the study's robot, built once per thread from its recipe.

    Raises:
        SettingError: If the study's ``payload_frame`` is not a frame of
            the robot (the message lists its frames): like a robot that
            does not load, this fails the whole study.
    """
    robots = _cache("robots")
    key = pickle.dumps(study.recipe)
    if key not in robots:
        robots[key] = study.recipe()
    robot = robots[key]
    frame = study.payload_frame
    if frame is not None and not robot.model.existFrame(frame):
        names = ", ".join(f.name for f in robot.model.frames)
        raise SettingError(
            f"payload_frame {frame!r} is not a frame of {robot.name!r}; "
            f"its frames: {names}"
        )
    return robot


def plant_for(study, key: tuple):
    """Return the plant of a plant key (see :meth:`Study.plant_key`).

    ``plant.payload_mass`` m [kg] adds a solid sphere of mass m and radius
    :data:`~finite_time_ctrl.mismatch.PAYLOAD_RADIUS` centred on the
    study's ``payload_frame`` (by default the arm's tip,
    :func:`~finite_time_ctrl.tip_frame.tip_frame`);
    ``plant.mass_scale`` s multiplies every body's mass and rotational
    inertia by s (centres of mass unchanged); ``plant.viscous_friction``
    [N m s/rad] and ``plant.coulomb_friction`` [N m] are added to every
    joint's damping and Coulomb friction (wrong friction). The controller
    keeps the nominal robot: these are model errors it does not know
    about.

    Raises:
        SettingError: If a payload or a friction is negative, a mass
            scale not > 0, or the payload frame not in the model.
    """
    plants = _cache("plants")
    # Everything the plant is built from: studies run one after another
    # in a worker share the cache.
    full = (pickle.dumps(study.recipe), study.payload_frame, study.dt, key)
    if full in plants:
        return plants[full]
    nominal = nominal_robot(study)
    values = dict(key)
    payload = values.get("plant.payload_mass", 0.0)
    scale = values.get("plant.mass_scale", 1.0)
    if not payload >= 0:
        raise SettingError(
            f"plant.payload_mass must be >= 0 [kg]; got {payload!r}"
        )
    if not scale > 0:
        raise SettingError(f"plant.mass_scale must be > 0; got {scale!r}")
    friction = []
    for name in ("viscous_friction", "coulomb_friction"):
        value = values.get(f"plant.{name}", 0.0)
        if not value >= 0:
            raise SettingError(f"plant.{name} must be >= 0; got {value!r}")
        friction.append(value)
    robot = nominal
    if payload != 0 or scale != 1 or any(friction):
        frame = study.payload_frame or tip_frame(nominal)
        robot = _modified(nominal, (payload, frame), scale, *friction)
    plant = PinocchioPlant(robot)
    if len(plants) > 64:  # a sweep of many payloads: keep memory bounded
        plants.clear()
    plants[full] = plant
    return plant


def pipeline_for(study, member: dict, robot: Robot):
    """Return the member's pipeline and disturbance on the nominal robot.

    The law is the member's controller with its gains; each condition
    factor adds a stage (in the order of the factors).

    Returns:
        ``(pipeline, disturbance)``, the disturbance a stage or None.

    Raises:
        GainError: If the member's gains are invalid.
        SettingError: If a condition's value is invalid.
    """
    name = member["controller"]
    gains = dict(study.controllers[name])
    for f in study.factors:
        if f.target == "gain":
            gains[f.parameter] = member[f.name]
    law = registry.of("law").get(name)(robot, **gains)
    stages = {
        kind: stage_specs.build_all(kind, study.stages.get(kind), robot)
        for kind in KINDS
    }
    seed = member_seed(study.seed, member["point"], member["seed"])
    for f in study.factors:
        if f.target == "condition":
            cond = study.condition(f.parameter)
            stage = cond.build(member[f.name], robot, seed=seed)
            if stage is not None:
                stages[cond.kind].append(stage)
    if len(stages["estimator"]) > 1:
        raise SettingError(
            "a member's loop has one estimator; two condition factors give "
            "one each"
        )
    pipeline = Pipeline(
        law,
        sensor=stages["sensor"] or None,
        estimator=stages["estimator"][0] if stages["estimator"] else None,
        actuator=stages["actuator"] or None,
    )
    disturbances = stages["disturbance"]
    disturbance = (
        None
        if not disturbances
        else disturbances[0]
        if len(disturbances) == 1
        else DisturbanceSum(disturbances)
    )
    return pipeline, disturbance


def reference_for(study, member: dict, robot: Robot):
    """Return the member's trajectory and initial configuration q0.

    Raises:
        ShapeError, TrajectoryError: If a parameter is invalid.
    """
    params = {k: v for k, v in study.trajectory.items() if k != "kind"}
    for f in study.factors:
        if f.target == "trajectory":
            params[f.parameter] = member[f.name]
    kind = study.trajectory.get("kind", "quintic")
    mid = 0.5 * (robot.lower_position_limit + robot.upper_position_limit)
    if not np.all(np.isfinite(mid)):
        mid = robot.neutral()
    if kind == "quintic":
        start = params.get("start", "mid")
        start = mid if isinstance(start, str) else np.asarray(start, float)
        offset = np.broadcast_to(
            np.asarray(params.get("offset", 0.3), float), (robot.nv,)
        )
        trajectory = Quintic(
            robot,
            start,
            offset=offset,
            duration=params.get("duration", study.t_final),
        )
    elif kind == "sinusoid":
        center = params.get("center", "mid")
        center = mid if isinstance(center, str) else center
        trajectory = Sinusoid(
            robot,
            params.get("amplitude", 0.2),
            params.get("frequency", 2.0),
            phase=params.get("phase", 0.0),
            center=center,
        )
    else:
        trajectory = PaperTrajectory()
    offset = member.get("initial.offset", study.initial_offset)
    q0 = robot.integrate(trajectory(0.0).q, np.full(robot.nv, float(offset)))
    return trajectory, q0


def _modified(
    nominal: Robot,
    payload: tuple,
    scale: float,
    viscous: float = 0.0,
    coulomb: float = 0.0,
) -> Robot:
    """Return the plant's robot: ``payload`` is (mass [kg], frame)."""
    mass, frame = payload
    robot = perturbed(
        nominal,
        mass_scale=scale,
        payload=payload if mass else None,
        name=f"{nominal.name}+payload{mass:g}kg@{frame}*mass{scale:g}"
        f"+friction{viscous:g},{coulomb:g}",
    )
    robot.damping = nominal.damping + viscous
    robot.coulomb_friction = nominal.coulomb_friction + coulomb
    return robot


def _cache(name: str) -> dict:
    if not hasattr(_CACHE, name):
        setattr(_CACHE, name, {})
    return getattr(_CACHE, name)
