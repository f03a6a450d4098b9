"""The sampled-data loop, written once for a batch of N members.

``simulate`` is the batch of one. At each control instant ``t_k`` the law
reads every member's state and reference; its torque, clipped to the
effort limits if asked, is held over ``[t_k, t_{k+1})`` while the plant
steps. A member whose state stops being finite stops there; the others
run on.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class LoopResult(NamedTuple):
    """What the loop computed: time-major arrays and who failed where."""

    q: np.ndarray  # (K+1, N, nq)
    v: np.ndarray  # (K+1, N, nv)
    tau: np.ndarray  # (K+1, N, nv)
    saturated: np.ndarray | None  # (K+1, N, nv) bool, or None
    n_done: np.ndarray  # (N,) samples stored per member
    failures: dict  # member -> message


def run_loop(plant, law, ref, q0, v0, n_steps, dt, limit, names):
    """Run the loop; return a :class:`LoopResult`.

    Args:
        plant: A :class:`~finite_time_ctrl.plants.Plant`.
        law: The batch's controller (``torques``, ``init_state``,
            ``update_state``).
        ref: Sampled references ``(q_d, v_d, a_d)``, each (K+1, N, ·).
        q0: Initial configurations, shape (N, nq).
        v0: Initial velocities, shape (N, nv).
        n_steps: Number of control periods K.
        dt: Control period [s].
        limit: Torque bound per joint (nv,) to clip to, or None.
        names: Joint names, for failure messages.
    """
    n, nq = q0.shape
    nv = v0.shape[1]
    Q = np.empty((n_steps + 1, n, nq))
    V = np.empty((n_steps + 1, n, nv))
    TAU = np.empty((n_steps + 1, n, nv))
    SAT = None if limit is None else np.zeros(TAU.shape, dtype=bool)
    lower = None if limit is None else -limit
    n_done = np.full(n, n_steps + 1)
    failures: dict[int, str] = {}
    diagnose = getattr(plant, "diagnose", None)
    ref_q, ref_v, ref_a = ref
    q, v = q0, v0
    state = law.init_state(n)
    for k in range(n_steps + 1):
        q_d, v_d, a_d = ref_q[k], ref_v[k], ref_a[k]
        tau = law.torques(q, v, q_d, v_d, a_d, state)
        if limit is not None:
            SAT[k] = np.abs(tau) > limit
            tau = np.minimum(np.maximum(tau, lower), limit)
        Q[k], V[k], TAU[k] = q, v, tau
        if k == n_steps or len(failures) == n:
            break
        if state is not None:
            state = law.update_state(state, dt, q, v, q_d, v_d, a_d)
        q_next, v_next = plant.step(q, v, tau, dt)
        # One dot product per array tells whether any entry left the
        # finite range (it also overflows once a |x| passes 1e154).
        if not (
            math.isfinite(np.vdot(v_next, v_next))
            and math.isfinite(np.vdot(q_next, q_next))
        ):
            bad = ~(
                np.isfinite(np.einsum("ij,ij->i", v_next, v_next))
                & np.isfinite(np.einsum("ij,ij->i", q_next, q_next))
            )
            for i in np.flatnonzero(bad).tolist():
                if i not in failures:
                    failures[i] = _failure_message(
                        diagnose, q, v, tau, q_next, v_next, i, k, dt, names
                    )
                    n_done[i] = k + 1
            # A failed member holds its last good state: the batch
            # arithmetic stays finite; its later samples are discarded.
            q_next = np.where(bad[:, None], q, q_next)
            v_next = np.where(bad[:, None], v, v_next)
        q, v = q_next, v_next
    return LoopResult(Q, V, TAU, SAT, n_done, failures)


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
    """Name the joint of a non-finite (or overflowing, > 1e150) state."""
    with np.errstate(invalid="ignore"):
        bad_v = ~np.isfinite(v) | (np.abs(v) > 1e150)
        bad_q = ~np.isfinite(q) | (np.abs(q) > 1e150)
    if bad_v.any():
        i = int(np.argmax(bad_v))
        name = names[i] if i < len(names) else f"#{i}"
        return (
            f"the plant diverged at t={t:.6g} s: the velocity of joint "
            f"{name!r} (index {i}) is {float(v[i])!r}"
        )
    i = int(np.argmax(bad_q))
    return (
        f"the plant diverged at t={t:.6g} s: configuration entry {i} is "
        f"{float(q[i])!r}"
    )
