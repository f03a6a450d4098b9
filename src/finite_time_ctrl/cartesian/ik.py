r"""A Cartesian target turned into a joint reference by differential IK.

At knots :math:`t_k` every ``dt`` the configuration :math:`q_k` is found
by Newton steps of pink's differential IK (``pink.solve_ik``, a QP per
step): the frame task drives the pose error to ``tolerance``, a posture
task (for a redundant arm) keeps the joints near a posture in the task's
null space, and every step respects the joints' position limits and
their velocity limits: the steps between two knots add up to at most
:math:`\dot q_{max}\,dt`. The joint reference is the cubic spline
(:class:`~finite_time_ctrl.trajectories.Spline`, C2) through the knots;
its velocity and acceleration are the spline's derivatives.

The posture task's cost pulls the solution off the pose by about its
weight times the posture error, so each knot ends with steps of the frame
task alone (Pinocchio's least-norm Newton step on SE(3), through pink's
QP with its Tikhonov damping of 1e-12), which leave the null space as the
posture made it. The velocity limit bounds the sum of a knot's steps,
not each: every step's QP bounds its displacement by what the steps
before it left of :math:`\dot q_{max}\,dt`.

pink solves the QP with a solver of ``qpsolvers``; the default, DAQP,
is a dual active-set method: it returns the exact solution of these
small dense QPs (a few tens of variables and bounds) instead of an
iterate within a tolerance as an operator-splitting solver such as OSQP
does, which the 1e-10 pose tolerance needs, and it is a small wheel with
no dependency.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._optional import require
from ..exceptions import IKError, SettingError, SingularityError
from ..trajectories import Spline
from . import kinematics as kin
from .pose_path import PosePath
from .singularity import ADVICE, MIN_MANIPULABILITY, singularity_report

#: Largest pose error accepted at a knot: position [m], orientation [rad].
TOLERANCE = 1e-10
#: Newton steps tried at a knot (the first ones with the posture task).
STEPS = 8
#: Cost of the posture task relative to the frame task (1 per m, per rad).
POSTURE_COST = 1e-2
#: Newton steps from the initial guess to the path's first pose.
START_STEPS = 200
#: Knots solved past ``t_final``: the natural spline's end condition
#: (zero acceleration) bends its last few intervals off the path (by
#: 1e-6 m on a 0.5 Hz circle); its effect shrinks by about 3.7 per knot
#: inward, so 8 knots more put the end of the run beyond it.
END_KNOTS = 8


@dataclass(frozen=True)
class IKResult:
    r"""The joint reference of a Cartesian target and how well it fits.

    Attributes:
        trajectory: The joint reference (a cubic spline through the knots),
            defined past the run's end by :data:`END_KNOTS` knots.
        frame: The frame's name.
        times: Knot times, shape (K,) [s].
        q: Configurations at the knots, shape (K, nq).
        position_error: Distance of the frame from the path at the
            knots, shape (K,) [m].
        orientation_error: Angle between the frame and the path at the
            knots, shape (K,) [rad].
        manipulability: :math:`\sqrt{\det(J J^T)}` at the knots, (K,).
        orientation: Whether the orientation was tracked (else position
            only).
    """

    trajectory: Spline
    frame: str
    times: np.ndarray
    q: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    manipulability: np.ndarray
    orientation: bool

    def __repr__(self) -> str:
        """Summarise the fit."""
        return (
            f"IKResult(frame={self.frame!r}, K={self.times.size}, "
            f"max position error={self.position_error.max():.3g} m, "
            f"max orientation error={self.orientation_error.max():.3g} rad, "
            f"min manipulability={self.manipulability.min():.3g})"
        )


def joint_reference(
    robot,
    frame: str,
    path: PosePath,
    q0,
    *,
    t_final: float | None = None,
    dt: float = 5e-3,
    orientation: bool = True,
    posture=None,
    posture_cost: float = POSTURE_COST,
    tolerance: float = TOLERANCE,
    min_manipulability: float = MIN_MANIPULABILITY,
    solver: str = "daqp",
) -> IKResult:
    """Return the joint reference that puts ``frame`` on ``path``.

    Args:
        robot: The robot.
        frame: The frame that follows the path (e.g. ``"panda_hand_tcp"``).
        path: A :class:`~finite_time_ctrl.cartesian.PosePath`.
        q0: Initial guess, shape (nq,): the first knot is the solution
            nearest to it that the Newton steps reach.
        t_final: End of the reference [s]; the path's end if omitted (it
            must then be finite).
        dt: Knot spacing [s], > 0; the spline's interpolation error
            between knots grows as dt^4 (5 ms puts it near 1e-10 m for a
            0.5 Hz circle).
        orientation: Track the orientation too (else the position only).
        posture: The posture the null space is drawn to, shape (nq,); the
            first knot if omitted.
        posture_cost: Weight of the posture task [1/rad], >= 0 (0: none).
        tolerance: Largest pose error left at a knot, > 0 [m and rad].
        min_manipulability: The IK stops with a
            :class:`~finite_time_ctrl.exceptions.SingularityError` where
            the manipulability falls below it.
        solver: The ``qpsolvers`` solver pink uses.

    Returns:
        The :class:`IKResult`.

    Raises:
        ImportError: If pink is not installed (``pip install
            "finite_time_ctrl[cartesian]"``).
        ModelError: If the robot has no such frame.
        SettingError: If ``dt``, ``t_final``, ``tolerance``,
            ``posture_cost`` or ``min_manipulability`` is invalid.
        SingularityError: Where the path brings the frame near a
            singularity (the message says where and which joint).
        IKError: If a knot's pose cannot be reached within ``tolerance``:
            out of reach, or stopped by a position or velocity limit
            (named).
    """
    pink, Configuration, limits_of = _pink()
    fid = kin.frame_id(robot, frame)
    t_end = path.t_end if t_final is None else float(t_final)
    _check_settings(dt, t_end, tolerance, posture_cost, min_manipulability)
    n = max(1, int(np.ceil((t_end - path.t_start) / dt - 1e-9)))
    h = (t_end - path.t_start) / n
    times = path.t_start + np.arange(n + 1 + END_KNOTS) * h
    target_p, target_R = path.sample(times)
    model = pin.Model(robot.model)  # pink sets attributes on its model
    data = model.createData()
    q = robot.configuration_vector(q0, "q0").copy()
    task = pink.tasks.FrameTask(
        frame, position_cost=1.0, orientation_cost=1.0 if orientation else 0
    )
    rows = np.arange(6 if orientation else 3)
    posture_task = None
    config_limit, budget = limits_of(model, robot.velocity_limit)
    solve = _solver(pink, Configuration, model, data, solver)
    # The first knot: from the guess, position limits only.
    task.set_target(pin.SE3(target_R[0], target_p[0]))
    q = _newton(
        solve,
        q,
        [task],
        [config_limit],
        1.0,
        START_STEPS,
        tolerance,
        lambda x: _errors(model, data, fid, x, target_p[0], target_R[0]),
    )
    errors = _errors(model, data, fid, q, target_p[0], target_R[0])
    if max(errors[0], errors[1] if orientation else 0.0) > tolerance:
        raise IKError(
            f"the path's first pose (t={times[0]:g} s) is out of reach of "
            f"{frame!r} from q0: after {START_STEPS} Newton steps the "
            f"frame is {errors[0]:.3g} m and {errors[1]:.3g} rad away; "
            "give a q0 nearer to it"
        )
    if posture_cost > 0:
        posture_task = pink.tasks.PostureTask(cost=posture_cost)
        posture_task.set_target(q.copy() if posture is None else posture)
    K = times.size
    Q = np.empty((K, robot.nq))
    pos_err, rot_err, w = np.empty(K), np.empty(K), np.empty(K)
    for k in range(K):
        if k:
            task.set_target(pin.SE3(target_R[k], target_p[k]))
            q = _knot(
                solve,
                q,
                task,
                posture_task,
                config_limit,
                budget(q, h),
                tolerance,
                orientation,
                lambda x: _errors(
                    model, data, fid, x, target_p[k], target_R[k]
                ),
            )
        pos_err[k], rot_err[k] = _errors(
            model, data, fid, q, target_p[k], target_R[k]
        )
        J = kin.jacobian(model, data, fid, q)[rows]
        w[k] = kin.manipulability(J)
        if w[k] < min_manipulability:
            report = singularity_report(
                robot,
                frame,
                q,
                rows=rows,
                threshold=min_manipulability,
                t=times[k],
            )
            raise SingularityError(
                f"differential IK: {report.message}", report
            )
        if max(pos_err[k], rot_err[k] if orientation else 0) > tolerance:
            raise IKError(
                _stopped(
                    robot,
                    frame,
                    times[k],
                    q,
                    Q[k - 1],
                    h,
                    pos_err[k],
                    rot_err[k],
                )
                + _near_singular(robot, frame, q, rows, w[k], w[0], times[k])
            )
        Q[k] = q
    trajectory = Spline(robot, times, Q, ends="natural")
    return IKResult(
        trajectory=trajectory,
        frame=frame,
        times=times,
        q=Q,
        position_error=pos_err,
        orientation_error=rot_err if orientation else np.zeros(K),
        manipulability=w,
        orientation=orientation,
    )


def _pink():
    pink = require("pink", "a Cartesian target")
    require("qpsolvers", "a Cartesian target")
    from pink import Configuration
    from pink.limits import ConfigurationLimit, Limit

    class KnotBudget(Limit):
        """Bound the steps of one knot: in all, ``|dq| <= qdot_max h``."""

        def __init__(self, model, vmax, q_start, h):
            self.model, self.q_start = model, q_start
            self.rows = np.flatnonzero(np.isfinite(vmax) & (vmax > 0))
            self.bound = vmax[self.rows] * h

        def compute_qp_inequalities(self, configuration, dt):
            if self.rows.size == 0:
                return None
            used = pin.difference(self.model, self.q_start, configuration.q)
            used = used[self.rows]
            P = np.eye(self.model.nv)[self.rows]
            G = np.vstack([P, -P])
            return G, np.hstack([self.bound - used, self.bound + used])

    def limits_of(model, vmax):
        def budget(q_start, h):
            return KnotBudget(model, vmax, q_start.copy(), h)

        return ConfigurationLimit(model), budget

    return pink, Configuration, limits_of


def _solver(pink, Configuration, model, data, solver):
    def solve(q, tasks, limits, step):
        configuration = Configuration(model, data, q, copy_data=False)
        v = pink.solve_ik(
            configuration,
            tasks,
            step,
            solver=solver,
            limits=list(limits),
            safety_break=False,
        )
        return pin.integrate(model, q, v * step)

    return solve


def _newton(solve, q, tasks, limits, step, steps, tolerance, errors):
    for _ in range(steps):
        if max(errors(q)) <= tolerance:
            break
        q = solve(q, tasks, limits, step)
    return q


def _knot(solve, q, task, posture, config, budget, tol, orientation, errors):
    """Newton steps to one knot, their displacements within ``qdot_max h``.

    The first of the :data:`STEPS` steps uses the posture task as well;
    the others the frame task alone.
    """
    for i in range(STEPS):
        e = errors(q)
        if max(e[0], e[1] if orientation else 0.0) <= tol:
            break
        tasks = [task] if (posture is None or i) else [task, posture]
        q = solve(q, tasks, (config, budget), 1.0)
    return q


def _errors(model, data, fid, q, p_d, R_d):
    p, R = kin.pose(model, data, fid, q)
    return (
        float(np.linalg.norm(p - p_d)),
        float(np.linalg.norm(pin.log3(R_d.T @ R))),
    )


def _stopped(robot, frame, t, q, q_prev, h, pos, rot) -> str:
    """Say why a knot was not reached: a limit, or out of reach."""
    dq = robot.difference(q_prev, q)
    vmax = robot.velocity_limit
    names = robot.velocity_names
    at_speed = np.flatnonzero(np.abs(dq) >= 0.999 * vmax * h)
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    near = np.flatnonzero(
        (np.minimum(q - lo, hi - q) < 1e-3) & np.isfinite(hi - lo)
    )
    if at_speed.size:
        j = int(at_speed[0])
        why = (
            f"joint {names[j]!r} is at its velocity limit "
            f"{vmax[j]:.4g} rad/s; slow the path down"
        )
    elif near.size:
        j = int(near[0])
        why = (
            f"configuration entry {j} is at its position limit "
            f"[{lo[j]:.4g}, {hi[j]:.4g}]; move the path or the posture"
        )
    else:
        why = "the pose is out of reach; move the path"
    return (
        f"differential IK: the frame {frame!r} is {pos:.3g} m and "
        f"{rot:.3g} rad from the path at t={t:.6g} s: {why}"
    )


def _near_singular(robot, frame, q, rows, w, w0, t) -> str:
    """Say where the manipulability has fallen to a tenth of its start.

    A path that runs into a singularity usually meets a velocity limit
    first (the joint speeds grow as the smallest singular value falls);
    the report says so instead of leaving only the limit.
    """
    if not w < 0.1 * w0:
        return ""
    report = singularity_report(robot, frame, q, rows=rows, threshold=w0, t=t)
    return (
        f". The manipulability has fallen to {w:.3g} from {w0:.3g} at the "
        f"start: {report.facts}. {ADVICE}"
    )


def _check_settings(dt, t_end, tolerance, posture_cost, min_w):
    checks = (
        ("dt", dt, lambda x: x > 0, "> 0 [s]"),
        ("t_final", t_end, lambda x: x > 0, "> 0 [s] (the path is endless)"),
        ("tolerance", tolerance, lambda x: x > 0, "> 0"),
        ("posture_cost", posture_cost, lambda x: x >= 0, ">= 0"),
        ("min_manipulability", min_w, lambda x: x >= 0, ">= 0"),
    )
    for name, value, ok, want in checks:
        try:
            good = np.isfinite(float(value)) and ok(float(value))
        except (TypeError, ValueError):
            good = False
        if not good:
            raise SettingError(
                f"{name} must be a finite number {want}; got {value!r}"
            )
