"""The sampled-data loop, written once for a batch of N members.

``simulate`` is the batch of one. At each control instant ``t_k`` the law
reads every member's state and reference; its torque, clipped to the
effort limits if asked, is held over ``[t_k, t_{k+1})`` while the plant
steps. A member whose state leaves :data:`STATE_BOUND` (or stops being
finite) stops there; the others run on. The loop records every K-th
instant (``record_every``) and samples the reference in chunks, so a long
rollout's memory is its record, not its horizon.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: Bound on every coordinate of the state [rad, m, rad/s, m/s]: a member
#: whose |q| or |v| passes it (or is not finite) has left any physical
#: range and fails there. No manipulator turns a joint at a million rad/s
#: or travels a million metres; a sampled loop that diverges gets there in
#: a few periods, long before overflow (``--dt 5`` on the paper's arm
#: reached |e| = 6.5e12 in two periods and was reported a success).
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
    plant, law, reference, q0, v0, n_steps, dt, limit, names, record_every=1
):
    """Run the loop; return a :class:`LoopResult`.

    Args:
        plant: A :class:`~finite_time_ctrl.plants.Plant`.
        law: The batch's controller (``torques``, ``init_state``,
            ``update_state``).
        reference: ``reference(k0, k1)`` returns the sampled references
            ``(q_d, v_d, a_d)`` of control instants ``k0 <= k < k1``, each
            (k1 - k0, N, ·).
        q0: Initial configurations, shape (N, nq).
        v0: Initial velocities, shape (N, nv).
        n_steps: Number of control periods K.
        dt: Control period [s].
        limit: Torque bound per joint (nv,) to clip to, or None.
        names: Joint names, for failure messages.
        record_every: Record every ``record_every``-th instant and the
            last; a failed member also keeps its last good instant.
    """
    n, nq = q0.shape
    nv = v0.shape[1]
    steps = record_steps(n_steps, record_every)
    rows = len(steps)
    Q, V, TAU, REF, SAT = allocate_record(rows, n, nq, nv, limit is not None)
    lower = None if limit is None else -limit
    n_done = np.full(n, rows)
    last_step = np.full(n, n_steps)
    failures: dict[int, str] = {}
    alive = np.ones(n, dtype=bool)
    diagnose = getattr(plant, "diagnose", None)
    bound2 = STATE_BOUND * STATE_BOUND
    q, v = q0, v0
    state = law.init_state(n)
    row = 0
    for k in range(n_steps + 1):
        if k % CHUNK == 0:
            chunk = reference(k, min(k + CHUNK, n_steps + 1))
        q_d, v_d, a_d = (r[k % CHUNK] for r in chunk)
        tau = law.torques(q, v, q_d, v_d, a_d, state)
        sat = None
        if limit is not None:
            sat = np.abs(tau) > limit
            tau = np.minimum(np.maximum(tau, lower), limit)
        sample = (q, v, tau, q_d, v_d, a_d, sat)
        recorded = steps[row] == k
        if recorded:
            # Failed members keep their rows; the others are written.
            who = slice(None) if not failures else alive
            _store(Q, V, TAU, REF, SAT, row, who, sample)
            row += 1
        if k == n_steps or not alive.any():
            break
        if state is not None:
            state = law.update_state(state, dt, q, v, q_d, v_d, a_d)
        q_next, v_next = plant.step(q, v, tau, dt)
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
                    diagnose, q, v, tau, q_next, v_next, i, k, dt, names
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
