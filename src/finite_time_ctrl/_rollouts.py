"""A member's Rollout from the loop's batch arrays."""

from __future__ import annotations

import numpy as np

from .rollout import DIVERGENCE_REMEDY, Rollout
from .tracking import lost_tracking, may_be_lost


def member_rollout(result, i, robot, dt, settings, single) -> Rollout:
    """Return member ``i``'s Rollout from a :class:`~._loop.LoopResult`.

    Args:
        result: The loop's result.
        i: The member.
        robot: The Robot of the plant (errors on its manifold).
        dt: The control period [s].
        settings: The member's settings (provenance).
        single: Whether the batch is one ``simulate`` call (messages then
            do not name the member).
    """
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
