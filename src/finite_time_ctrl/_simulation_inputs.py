"""The checked inputs of a simulation: members, sizes, horizon, record.

``simulate`` and ``simulate_batch`` read their arguments here, once: the
plant, one pipeline, reference and disturbance per member, the initial
states, the period and horizon. Every refusal names the argument and the
value.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from ._checks import period_count, positive_number, real_array
from .exceptions import SettingError, ShapeError
from .pipeline import Pipeline, as_disturbance, as_pipeline
from .plants import PinocchioPlant, Plant
from .robot import Robot
from .trajectories.base import Trajectory


class Members(NamedTuple):
    """One batch, checked: what every member runs and where it starts."""

    plant: object
    pipelines: list  # (N,) Pipeline
    trajectories: list  # (N,) Trajectory
    disturbances: list  # (N,) Disturbance or None
    q0: np.ndarray  # (N, nq)
    v0: np.ndarray  # (N, nv)
    n_steps: int
    dt: float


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


def members(
    plant,
    controller,
    trajectory,
    q0,
    v0,
    *,
    stages,
    disturbance,
    t_final,
    dt,
    substeps,
    integrator,
    single,
) -> Members:
    """Return the checked members of a batch (of one if ``single``).

    Raises:
        ShapeError, TypeError, SettingError: Naming the argument.
    """
    plant = as_plant(plant, substeps, integrator)
    nq, nv = plant.nq, plant.nv
    Q0 = initial_states(q0, nq, "q0", "nq", single)
    n = Q0.shape[0]
    if v0 is None:
        V0 = np.zeros((n, nv))
    else:
        V0 = initial_states(v0, nv, "v0", "nv", single)
        if V0.shape[0] != n:
            raise ShapeError(
                f"v0 has {V0.shape[0]} rows but q0 has {n}: one initial "
                f"velocity per member, shape ({n}, {nv})"
            )
    pipelines = _pipelines(controller, n, stages)
    trajectories = per_member(trajectory, Trajectory, n, "trajectory")
    if single or disturbance is None or not _is_sequence(disturbance):
        disturbances = [as_disturbance(disturbance)] * n
    else:
        disturbances = [as_disturbance(d) for d in _n_of(disturbance, n)]
    for p in distinct(pipelines):
        check_sizes("the controller's robot", p.robot, plant)
    for tr in distinct(trajectories):
        check_sizes("the trajectory", tr, plant)
    for d in distinct(disturbances):
        if d is not None:
            check_sizes("the disturbance's robot", d.robot, plant)
    dt = positive_number(dt, "dt", "[s]")
    t_final = positive_number(t_final, "t_final", "[s]")
    n_steps = period_count(t_final, dt)
    if n_steps < 1 or abs(n_steps * dt - t_final) > 1e-9 * t_final:
        raise SettingError(
            f"t_final must be a positive integer multiple of dt; got "
            f"t_final={t_final!r}, dt={dt!r} (ratio {t_final / dt:.6g})"
        )
    for p in distinct(pipelines):
        p.check_period(dt)
    for d in distinct(disturbances):
        if d is not None:
            d.check_period(dt)
    return Members(
        plant, pipelines, trajectories, disturbances, Q0, V0, n_steps, dt
    )


def _pipelines(controller, n, stages) -> list:
    """One Pipeline per member; stages given beside laws are shared."""
    if isinstance(controller, (Pipeline,)) or not _is_sequence(controller):
        return [as_pipeline(controller, **stages)] * n
    items = _n_of(controller, n, "controllers", "controller")
    made: dict[int, Pipeline] = {}
    out = []
    for i, c in enumerate(items):
        if id(c) not in made:
            try:
                made[id(c)] = as_pipeline(c, **stages)
            except TypeError as err:
                raise TypeError(f"controller[{i}]: {err}") from None
        out.append(made[id(c)])
    return out


def initial_states(x, size, name, size_name, single):
    """Return initial states as a float (N, size) array, checked."""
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


def per_member(value, kind, n, name):
    """Return one ``kind`` per member from one or a sequence of N."""
    if isinstance(value, kind):
        return [value] * n
    if _is_sequence(value):
        items = _n_of(value, n, f"{name.rstrip('y')}ies", name)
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


def _n_of(value, n, plural="disturbances", name="disturbance"):
    items = list(value)
    if len(items) != n:
        raise ShapeError(
            f"{len(items)} {plural} for {n} members: give one {name} or "
            f"a sequence of N={n}"
        )
    return items


def _is_sequence(value) -> bool:
    return isinstance(value, Sequence) and not isinstance(value, str)


def distinct(items):
    """Return the distinct objects of ``items``, in order."""
    return list({id(x): x for x in items}.values())


def check_sizes(what, obj, plant):
    """Refuse an object whose nq, nv are not the plant's."""
    if (obj.nq, obj.nv) != (plant.nq, plant.nv):
        raise ShapeError(
            f"{what} has nq={obj.nq}, nv={obj.nv} but the plant has "
            f"nq={plant.nq}, nv={plant.nv}"
        )


def record_every(k) -> int:
    """Return the record's decimation, an integer >= 1."""
    if isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 1:
        raise SettingError(
            f"record_every must be an integer >= 1 (1 keeps every period); "
            f"got record_every={k!r}"
        )
    return int(k)


def threads(n_threads, n, on_engine, cores) -> int:
    """Return the thread count of a batch of ``n`` members.

    Raises:
        SettingError: If ``n_threads`` is not None or an integer >= 1.
    """
    if n_threads is not None and (
        isinstance(n_threads, bool)
        or not isinstance(n_threads, numbers.Integral)
        or n_threads < 1
    ):
        raise SettingError(
            f"n_threads must be an integer >= 1 or None; got "
            f"n_threads={n_threads!r}"
        )
    if n_threads is None:
        n_threads = cores if on_engine else 1
    return min(int(n_threads), n, cores)


def sampled(trajectory, t, nq, nv):
    """Sample a trajectory at times ``t`` (K,), checking what it returns.

    Returns:
        ``(q_d, v_d, a_d)``, shapes (K, nq), (K, nv), (K, nv).

    Raises:
        ShapeError: If the trajectory returns other shapes.
    """
    out = trajectory.sample(t)
    for name, x, size in zip(("q", "v", "a"), out, (nq, nv, nv)):
        if np.shape(x) != (t.size, size):
            raise ShapeError(
                f"{trajectory!r}.sample(t) returned {name} of shape "
                f"{np.shape(x)} for {t.size} times; expected "
                f"({t.size}, {size})"
            )
    return out
