"""Checks of a reference against a robot's position and velocity limits.

Only limits the URDF states are checked: a revolute or prismatic joint whose
range is empty (``lower == upper``, what exporters write for "no limit") and
velocity limits that are 0 or infinite are skipped. Continuous joints have
no position limit; mimic joints follow their primary joint.
"""

from __future__ import annotations

import warnings

import numpy as np

from .exceptions import LimitWarning, TrajectoryError
from .trajectories.base import Reference, Trajectory

_ACTIONS = ("warn", "error")


def position_limited_joints(robot):
    """Return ``(name, idx_q, lower, upper)`` of each position-limited joint.

    Args:
        robot: A :class:`~finite_time_ctrl.Robot`.
    """
    model = robot.model
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    out = []
    for i in range(1, model.njoints):
        joint = model.joints[i]
        if joint.nq != 1 or joint.nv != 1:
            continue
        k = joint.idx_q
        if np.isfinite(lo[k]) and np.isfinite(hi[k]) and lo[k] < hi[k]:
            out.append((model.names[i], k, float(lo[k]), float(hi[k])))
    return out


def limit_violations(robot, ref: Reference, t) -> list[str]:
    """Return one line per joint whose reference leaves its limits.

    Args:
        robot: The robot.
        ref: Sampled reference, shapes (N, nq), (N, nv), (N, nv).
        t: Sample times, shape (N,) [s].
    """
    t = np.asarray(t, dtype=float)
    q, v = np.atleast_2d(ref.q), np.atleast_2d(ref.v)
    out = []
    for name, k, lo, hi in position_limited_joints(robot):
        bad = (q[:, k] < lo) | (q[:, k] > hi)
        if np.any(bad):
            n = int(np.argmax(bad))
            out.append(
                f"joint {name!r}: q_d={q[n, k]:.6g} at t={t[n]:.6g} s is "
                f"outside its position limits [{lo:.6g}, {hi:.6g}]"
            )
    vmax = robot.velocity_limit
    names = robot.velocity_names
    for j in range(robot.nv):
        if not (np.isfinite(vmax[j]) and vmax[j] > 0):
            continue
        bad = np.abs(v[:, j]) > vmax[j]
        if np.any(bad):
            n = int(np.argmax(bad))
            out.append(
                f"joint {names[j]!r}: |v_d|={abs(v[n, j]):.6g} at "
                f"t={t[n]:.6g} s exceeds its velocity limit {vmax[j]:.6g}"
            )
    return out


def check_reference(robot, ref, t, *, on_violation="error") -> list[str]:
    """Warn or raise if a sampled reference leaves the robot's limits.

    Args:
        robot: The robot.
        ref: Sampled reference (:class:`Reference` of arrays).
        t: Sample times, shape (N,) [s].
        on_violation: ``"warn"`` (a :class:`LimitWarning`) or ``"error"``.

    Returns:
        The violations found (empty if none).

    Raises:
        TrajectoryError: If ``on_violation="error"`` and a limit is left,
            or ``on_violation`` is not one of ``"warn"``, ``"error"``.
    """
    if on_violation not in _ACTIONS:
        raise TrajectoryError(
            f"on_violation must be one of {', '.join(_ACTIONS)}; got "
            f"{on_violation!r}"
        )
    found = limit_violations(robot, ref, t)
    if found:
        text = "the reference leaves the robot's limits: " + "; ".join(found)
        if on_violation == "error":
            raise TrajectoryError(text)
        warnings.warn(text, LimitWarning, stacklevel=3)
    return found


def check_limits(
    robot,
    trajectory: Trajectory,
    t=None,
    *,
    on_violation="error",
    dt: float = 1e-3,
) -> list[str]:
    """Check a trajectory against a robot's position and velocity limits.

    Args:
        robot: The robot.
        trajectory: The reference.
        t: Times to check, shape (N,) [s]; by default every ``dt`` over
            ``[t_start, t_end]`` (10 s past ``t_start`` if unbounded).
        on_violation: ``"warn"`` or ``"error"``.
        dt: Sampling step [s] used when ``t`` is omitted.

    Returns:
        The violations found (empty if none).

    Raises:
        TrajectoryError: See :func:`check_reference`.
    """
    if t is None:
        end = trajectory.t_end
        if not np.isfinite(end):
            end = trajectory.t_start + 10.0
        n = max(int(np.ceil((end - trajectory.t_start) / dt)), 1)
        t = np.linspace(trajectory.t_start, end, n + 1)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return check_reference(
        robot, trajectory.sample(t), t, on_violation=on_violation
    )
