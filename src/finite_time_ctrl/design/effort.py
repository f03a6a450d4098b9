r"""The fastest uniform speed-up of a design within an effort budget.

Speeding every joint up by the same c (gains :math:`(c^2 K_p, c^{2-a_2}
K_d)`) divides every settling time by c and raises the torques the
transient needs. The budget is a fraction of each joint's effort limit;
the answer is found with the batch: a sweep of c runs as one
:func:`~finite_time_ctrl.simulate_batch` (the members' gains stacked into
one law), then the bracket around the first c that exceeds the budget is
swept again, finer, until it is narrower than ``rtol``. Beside the
simulated peaks, the exact-model prediction: the inverse dynamics along
the continuous error of Eq. (9), :math:`\tau(t) = \mathrm{ID}(q_d + e,
\dot q_d + \dot e, \ddot q_d + \ddot e)`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exceptions import SettingError, ShapeError
from ..simulate import simulate_batch
from .settling import error_trajectory

#: Members of each sweep of c.
SWEEP = 12


@dataclass(frozen=True)
class EffortResult:
    """The fastest speed-up within the budget, with its torques.

    Attributes:
        speedup: The largest c found within the budget (the bracket's
            lower end), relative to the design's gains.
        bracket: (c_ok, c_over): c_ok is within the budget, c_over is not
            (inf if no c up to the sweep's end exceeded it).
        limit: The budget per joint, budget x effort limit, (nv,) [N m].
        simulated_peak: Peak ``|tau|`` of the rollout at ``speedup``, (nv,).
        predicted_peak: Peak ``|tau|`` of the exact-model prediction at
            ``speedup``, (nv,) [N m].
    """

    speedup: float
    bracket: tuple[float, float]
    limit: np.ndarray
    simulated_peak: np.ndarray
    predicted_peak: np.ndarray


def effort_limits(robot, budget, limits=None) -> np.ndarray:
    """Return ``budget * limits`` per joint, (nv,), after checking both.

    Args:
        robot: The robot (its URDF effort limits if ``limits`` is None).
        budget: Fraction of the limits, in (0, 1].
        limits: Effort limits, shape (nv,) [N m]; the robot's if None.

    Raises:
        SettingError: If ``budget`` is outside (0, 1] or a limit is not a
            finite number > 0.
        ShapeError: If ``limits`` does not have the robot's size.
    """
    if isinstance(budget, bool) or not (
        isinstance(budget, (int, float)) and 0.0 < budget <= 1.0
    ):
        raise SettingError(
            f"the effort budget must be a fraction of the effort limits in "
            f"(0, 1]; got {budget!r}"
        )
    lim = robot.effort_limit if limits is None else limits
    lim = np.asarray(lim, dtype=float)
    if lim.shape != (robot.nv,):
        raise ShapeError(
            f"limits has shape {lim.shape} but the robot has nv={robot.nv}"
        )
    bad = ~(np.isfinite(lim) & (lim > 0))
    if np.any(bad):
        i = int(np.argmax(bad))
        source = "the URDF's effort limits" if limits is None else "limits"
        raise SettingError(
            f"an effort budget needs a finite limit > 0 on every joint; "
            f"{source} give {float(lim[i])!r} for joint "
            f"{robot.velocity_names[i]!r} (index {i}); give the limits "
            f"(limits=, or ftc design --effort-limits)"
        )
    return budget * lim


def predicted_torques(robot, trajectory, design, c, t):
    """Return the exact-model torques of the design sped up by c, (K, nv).

    Args:
        robot: The (nominal = plant) robot.
        trajectory: The reference.
        design: A :class:`~finite_time_ctrl.design.FIDCDesign`.
        c: The uniform speed-up.
        t: Times from the trajectory's start, shape (K,) [s].
    """
    ref = trajectory.sample(trajectory.t_start + t)
    nv = robot.nv
    e = np.empty((t.size, nv))
    de, dde = np.empty_like(e), np.empty_like(e)
    gains = design.scaled(c)
    for j in range(nv):
        e[:, j], de[:, j], dde[:, j] = error_trajectory(
            gains["Kp"][j],
            gains["Kd"][j],
            design.a1,
            design.a2,
            design.e0[j],
            design.de0[j],
            t,
        )
    q = robot.integrate(ref.q, e)
    return robot.inverse_dynamics(q, ref.v + de, ref.a + dde)


def fastest_within_effort(
    robot,
    trajectory,
    q0,
    design,
    *,
    budget,
    t_final,
    dt,
    v0=None,
    limits=None,
    plant=None,
    c_range=(1e-2, 1e2),
    rtol=2e-3,
):
    r"""Return the largest uniform speed-up whose rollout stays in budget.

    Args:
        robot: The nominal robot (the controllers' model).
        trajectory: The reference.
        q0: Initial configuration, shape (nq,).
        design: The :class:`~finite_time_ctrl.design.FIDCDesign` to speed
            up (c = 1 is the design itself).
        budget: Fraction of the effort limits, in (0, 1].
        t_final: Rollout duration [s].
        dt: Control period [s].
        v0: Initial velocity, shape (nv,); zero if omitted.
        limits: Effort limits (nv,) [N m]; the robot's URDF limits if None.
        plant: The simulated robot or plant; ``robot`` if None.
        c_range: (lowest, highest) c swept, 0 < lowest < highest.
        rtol: Relative width of the final bracket on c.

    Returns:
        An :class:`EffortResult`.

    Raises:
        SettingError: If the budget, limits or ``c_range`` are invalid, or
            even the lowest c exceeds the budget.
        ShapeError: If ``limits`` or ``q0`` has the wrong size.
    """
    cap = effort_limits(robot, budget, limits)
    lo, hi = (float(x) for x in c_range)
    if not (0.0 < lo < hi and math.isfinite(hi)):
        raise SettingError(
            f"c_range must be (lowest, highest) with 0 < lowest < highest; "
            f"got {c_range!r}"
        )
    plant = robot if plant is None else plant
    q0 = np.asarray(q0, dtype=float)
    if q0.shape != (robot.nq,):
        raise ShapeError(
            f"q0 has shape {q0.shape} but the robot has nq={robot.nq}"
        )

    def peaks(cs):
        ctrls = [design.controller(robot, c) for c in cs]
        n = len(cs)
        ros = simulate_batch(
            plant,
            ctrls,
            trajectory,
            np.tile(q0, (n, 1)),
            None if v0 is None else np.tile(v0, (n, 1)),
            t_final=t_final,
            dt=dt,
            throw=False,
        )
        out = []
        for ro in ros:
            if not ro.success:
                out.append(np.full(robot.nv, np.inf))
            else:
                out.append(np.abs(ro.tau).max(axis=0))
        return np.array(out)

    c_ok, c_over = None, math.inf
    grid = np.geomspace(lo, hi, SWEEP)
    while True:
        p = peaks(grid)
        within = np.all(p <= cap, axis=1)
        if not within[0] and c_ok is None:
            raise SettingError(
                f"even the slowest speed-up swept, c={grid[0]:.3g}, exceeds "
                f"the effort budget (peak |tau| {np.round(p[0], 3)} against "
                f"{np.round(cap, 3)} N m); lower c_range or raise the budget"
            )
        first_over = np.flatnonzero(~within)
        i = int(first_over[0]) if first_over.size else grid.size
        if i > 0:
            c_ok, p_ok = float(grid[i - 1]), p[i - 1]
        if i < grid.size:
            c_over = float(grid[i])
        if math.isinf(c_over) or c_over / c_ok - 1.0 <= rtol:
            break
        grid = np.geomspace(c_ok, c_over, SWEEP + 2)[1:-1]
    t = np.arange(round(t_final / dt) + 1) * dt
    predicted = np.abs(predicted_torques(robot, trajectory, design, c_ok, t))
    return EffortResult(
        speedup=c_ok,
        bracket=(c_ok, c_over),
        limit=cap,
        simulated_peak=p_ok,
        predicted_peak=predicted.max(axis=0),
    )
