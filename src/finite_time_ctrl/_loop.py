"""The sampled-data loop, written once for a batch of N members.

``simulate`` is the batch of one. At each control instant ``t_k`` every
member's pipeline (sensor, estimator, law, actuator:
:mod:`finite_time_ctrl.pipeline`) turns its state and reference into a
torque, held over ``[t_k, t_{k+1})`` while the plant steps under it and
the disturbances. A member whose state leaves :data:`STATE_BOUND` (or
stops being finite) stops there; the others run on. The loop records every
K-th instant (``record_every``) and samples the reference in chunks, so a
long rollout's memory is its record, not its horizon.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: Bound on every coordinate of the state [rad, m, rad/s, m/s]: a member
#: whose |q| or |v| passes it (or is not finite) has left any physical
#: range and fails there. No manipulator turns a joint at a million rad/s
#: or travels a million metres; a sampled loop that diverges gets there in
#: a few periods, long before overflow, where a bound of inf would let a
#: diverged rollout end as a success.
STATE_BOUND = 1e6
#: Control periods whose reference is sampled at once: the reference is
#: sampled chunk by chunk, never for the whole horizon.
CHUNK = 4096


class LoopResult(NamedTuple):
    """What the loop computed: time-major arrays and who failed where.

    Row ``r`` holds the control instant ``steps[r]``, except the last row
    of a member that failed between record steps, which holds its last
    good instant ``last_step[i]``.
    """

    q: np.ndarray  # (R, N, nq)
    v: np.ndarray  # (R, N, nv)
    tau: np.ndarray  # (R, N, nv)
    ref: tuple  # (q_d, v_d, a_d), each (R, N, ·)
    saturated: np.ndarray | None  # (R, N, nv) bool, or None
    steps: np.ndarray  # (R,) control instant of each row
    n_done: np.ndarray  # (N,) rows stored per member
    last_step: np.ndarray  # (N,) control instant of each member's last row
    failures: dict  # member -> message


def record_steps(n_steps: int, record_every: int) -> np.ndarray:
    """Return the recorded control instants: every K-th and the last."""
    steps = np.arange(0, n_steps + 1, record_every)
    if steps[-1] != n_steps:
        steps = np.append(steps, n_steps)
    return steps


def allocate_record(rows, n, nq, nv, saturate, member_major=False):
    """Return the record arrays Q, V, TAU, REF (3 arrays) and SAT or None.

    Indexed time-major, ``[row, member]`` (see :class:`LoopResult`). With
    ``member_major`` each is a transposed view of storage laid out member
    by member, so that a member's rows are contiguous: the layout of a
    loop that runs each member on its own (the engine), whose Rollouts
    then take their arrays without a copy.
    """

    def new(size, make=np.empty, dtype=float):
        if not member_major:
            return make((rows, n, size), dtype)
        return make((n, rows, size), dtype).transpose(1, 0, 2)

    Q, V, TAU = new(nq), new(nv), new(nv)
    REF = (new(nq), new(nv), new(nv))
    SAT = new(nv, np.zeros, bool) if saturate else None
    return Q, V, TAU, REF, SAT


def run_loop(
    plant,
    groups,
    disturbances,
    reference,
    q0,
    v0,
    n_steps,
    dt,
    names,
    record_every=1,
    saturate=False,
):
    """Run the loop; return a :class:`LoopResult`.

    At each instant ``t_k = k dt``: the pipelines compute the torques from
    the plant's state and the reference; the record keeps the instant; the
    disturbances are sampled; the plant steps over the period under the
    torque plus the disturbance, both held.

    Args:
        plant: A :class:`~finite_time_ctrl.plants.Plant`.
        groups: The pipelines, as :class:`~finite_time_ctrl._groups.Group`
            objects covering every member.
        disturbances: The disturbance stages, as groups (possibly none).
        reference: ``reference(k0, k1)`` returns the sampled references
            ``(q_d, v_d, a_d)`` of control instants ``k0 <= k < k1``, each
            (k1 - k0, N, ·).
        q0: Initial configurations, shape (N, nq).
        v0: Initial velocities, shape (N, nv).
        n_steps: Number of control periods K.
        dt: Control period [s].
        names: Joint names, for failure messages.
        record_every: Record every ``record_every``-th instant and the
            last; a failed member also keeps its last good instant.
        saturate: Whether to record which torques a pipeline's final
            saturation clipped.
    """
    n, nq = q0.shape
    nv = v0.shape[1]
    steps = record_steps(n_steps, record_every)
    rows = len(steps)
    Q, V, TAU, REF, SAT = allocate_record(rows, n, nq, nv, saturate)
    n_done = np.full(n, rows)
    last_step = np.full(n, n_steps)
    failures: dict[int, str] = {}
    alive = np.ones(n, dtype=bool)
    diagnose = getattr(plant, "diagnose", None)
    bound2 = STATE_BOUND * STATE_BOUND
    q, v = q0, v0
    states = [g.item.init_state(_count(g, n)) for g in groups]
    d_states = [g.item.init_state(_count(g, n)) for g in disturbances]
    control = _control(groups, n, nv, saturate)
    row = 0
    for k in range(n_steps + 1):
        t = k * dt
        if k % CHUNK == 0:
            chunk = reference(k, min(k + CHUNK, n_steps + 1))
        q_d, v_d, a_d = (r[k % CHUNK] for r in chunk)
        tau, sat = control(q, v, q_d, v_d, a_d, states, t, dt)
        sample = (q, v, tau, q_d, v_d, a_d, sat)
        recorded = steps[row] == k
        if recorded:
            # Failed members keep their rows; the others are written.
            who = slice(None) if not failures else alive
            _store(Q, V, TAU, REF, SAT, row, who, sample)
            row += 1
        if k == n_steps or not alive.any():
            break
        applied = _disturbed(tau, disturbances, d_states, q, v, t, dt)
        q_next, v_next = plant.step(q, v, applied, dt)
        # One dot product per array tells whether an entry may have left
        # the bound (NaN compares False); only then look member by member.
        if not (
            np.vdot(v_next, v_next) <= bound2
            and np.vdot(q_next, q_next) <= bound2
        ):
            bad = ~(
                (np.abs(v_next) <= STATE_BOUND).all(axis=1)
                & (np.abs(q_next) <= STATE_BOUND).all(axis=1)
            )
            for i in np.flatnonzero(bad & alive).tolist():
                failures[i] = _failure_message(
                    diagnose, q, v, applied, q_next, v_next, i, k, dt, names
                )
                alive[i] = False
                last_step[i] = k
                if recorded:
                    n_done[i] = row
                else:
                    # Its last good instant goes in the next row, which
                    # no later record step writes for a failed member.
                    _store(Q, V, TAU, REF, SAT, row, i, sample)
                    n_done[i] = row + 1
            # A failed member holds its last good state: the batch
            # arithmetic stays finite; its later samples are discarded.
            q_next = np.where(bad[:, None], q, q_next)
            v_next = np.where(bad[:, None], v, v_next)
        q, v = q_next, v_next
    return LoopResult(Q, V, TAU, REF, SAT, steps, n_done, last_step, failures)


def _count(group, n):
    return n if group.rows is None else len(group.rows)


def _control(groups, n, nv, saturate):
    """Return ``control(q, v, q_d, v_d, a_d, states, t, dt)`` of the batch.

    It returns the torques (N, nv) and the saturation mask (or None), and
    advances ``states`` (one per group) in place.
    """
    if len(groups) == 1:
        pipeline = groups[0].item

        def one(q, v, q_d, v_d, a_d, states, t, dt):
            tau, sat, states[0] = pipeline.control(
                q, v, q_d, v_d, a_d, states[0], t=t, dt=dt
            )
            if saturate and sat is None:
                sat = np.zeros(tau.shape, dtype=bool)
            return tau, sat

        return one

    def each(q, v, q_d, v_d, a_d, states, t, dt):
        tau = np.empty((q.shape[0], nv))
        sat = np.zeros((q.shape[0], nv), dtype=bool) if saturate else None
        for i, (r, pipeline) in enumerate(groups):
            tau[r], s, states[i] = pipeline.control(
                q[r], v[r], q_d[r], v_d[r], a_d[r], states[i], t=t, dt=dt
            )
            if s is not None and sat is not None:
                sat[r] = s
        return tau, sat

    return each


def _disturbed(tau, groups, states, q, v, t, dt):
    """Return ``tau`` plus the disturbances' torques (``tau`` if none)."""
    if not groups:
        return tau
    out = tau.copy()
    for i, (r, stage) in enumerate(groups):
        if r is None:
            d, states[i] = stage.torque(q, v, states[i], t=t, dt=dt)
            out += d
        else:
            d, states[i] = stage.torque(q[r], v[r], states[i], t=t, dt=dt)
            out[r] += d
    return out


def _store(Q, V, TAU, REF, SAT, row, who, sample):
    """Write the members ``who`` of ``sample`` into record row ``row``."""
    q, v, tau, q_d, v_d, a_d, sat = sample
    Q[row, who], V[row, who], TAU[row, who] = q[who], v[who], tau[who]
    for out, x in zip(REF, (q_d, v_d, a_d)):
        out[row, who] = x[who]
    if SAT is not None:
        SAT[row, who] = sat[who]


def _failure_message(diagnose, q, v, tau, q_next, v_next, i, k, dt, names):
    """Say why member ``i`` failed over ``[t_k, t_k+1]``."""
    rows = slice(i, i + 1)
    why = None
    if diagnose is not None:
        why = diagnose(q[rows], v[rows], tau[rows], dt)
    if why is not None:
        return f"{why} between t={k * dt:.6g} s and t={(k + 1) * dt:.6g} s"
    return divergence_message(q_next[i], v_next[i], (k + 1) * dt, names)


def divergence_message(q, v, t, names):
    """Name the joint of a state beyond :data:`STATE_BOUND` or not finite."""
    with np.errstate(invalid="ignore"):
        bad_v = ~(np.abs(v) <= STATE_BOUND)
        bad_q = ~(np.abs(q) <= STATE_BOUND)
    if bad_v.any():
        i = int(np.argmax(bad_v))
        name = names[i] if i < len(names) else f"#{i}"
        return (
            f"the plant diverged at t={t:.6g} s: the velocity of joint "
            f"{name!r} (index {i}) is {float(v[i])!r}{_beyond}"
        )
    i = int(np.argmax(bad_q))
    return (
        f"the plant diverged at t={t:.6g} s: configuration entry {i} is "
        f"{float(q[i])!r}{_beyond}"
    )


_beyond = f" (the state bound is |x| <= {STATE_BOUND:g})"
