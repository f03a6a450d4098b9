"""What made a rollout, recorded in its settings: every stage, the engine.

``Rollout.settings`` (and the ``settings`` of ``metrics.json``) say what
ran: the plant by class with its integrator and substeps, each member's
pipeline stage by stage (class and parameters), the disturbance, which
engine ran the loop and, if NumPy, why.
"""

from __future__ import annotations

from .stage import plain


def describe_plant(plant, dt: float) -> dict:
    """Return the plant's description at period ``dt``, as JSON-ready data.

    A plant that defines ``describe(dt)`` says it itself; any other is
    named by its class and repr.
    """
    describe = getattr(plant, "describe", None)
    if describe is not None:
        return plain(describe(dt))
    cls = type(plant)
    return {
        "class": f"{cls.__module__}.{cls.__qualname__}",
        "repr": repr(plant),
    }


def batch_settings(members, *, plan, reason, saturate, record_every, robot):
    """Return the settings every member of a batch shares.

    Args:
        members: The checked :class:`~finite_time_ctrl._simulation_inputs.
            Members`.
        plan: The engine's plan, or None (NumPy ran).
        reason: Why NumPy ran, or None.
        saturate: Whether ``saturate=True`` was asked.
        record_every: The record's decimation.
        robot: The Robot naming the plant's joints.
    """
    return {
        "dt": members.dt,
        "t_final": members.n_steps * members.dt,
        "saturate": bool(saturate),
        "record_every": record_every,
        "engine": "numpy" if plan is None else plan.name,
        "engine_reason": reason,
        "dynamics": "generic" if plan is None else plan.dynamics,
        "robot": robot.name,
        "plant": describe_plant(members.plant, members.dt),
        "plant_urdf": None
        if robot.urdf_path is None
        else str(robot.urdf_path),
        "plant_package_dirs": list(robot.package_dirs),
        # How to build the plant's robot again (ftc view reads it).
        "plant_load": robot.source,
        "joint_names": robot.joint_names,
    }


def member_settings(shared, members, i, *, described, batch):
    """Return member ``i``'s settings: the shared ones and its own stages.

    Args:
        shared: :func:`batch_settings`.
        members: The checked members.
        i: The member.
        described: Descriptions already made, by object id (a pipeline's
            description costs more than a short member's arrays).
        batch: ``{"size": N, "n_threads": n}`` for a batch, or None.
    """
    pipeline = members.pipelines[i]
    disturbance = members.disturbances[i]
    trajectory = members.trajectories[i]
    out = dict(
        shared,
        q0=members.q0[i].tolist(),
        v0=members.v0[i].tolist(),
        controller=type(pipeline.law).__name__,
        controller_repr=_once(described, pipeline.law, repr),
        pipeline=_once(described, pipeline, lambda p: p.describe()),
        disturbance=None
        if disturbance is None
        else _once(described, disturbance, lambda d: d.describe()),
        trajectory=_once(described, trajectory, repr),
    )
    if batch is not None:
        out["batch"] = {"member": i, **batch}
    return out


def _once(cache, obj, make):
    key = id(obj)
    if key not in cache:
        cache[key] = make(obj)
    return cache[key]
