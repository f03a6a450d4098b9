"""The batched kernels of ``simulate_batch``: torque, plant, RK4 on (N, ·).

Each kernel repeats, operation for operation, its single-rollout
counterpart (the controllers' ``compute_torque``, ``Robot._fd``,
``simulate._rk4_*``) on arrays with one row per member, so that a batch
member and the single rollout agree bit for bit.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy import copysign, fabs, power

from . import _fast
from .controllers import CTSM, FIDC, IDC
from .simulate import _rk4_constants


# ----------------------------------------------------------------------
# Torque: one vectorised law for FIDC, IDC, CTSM; member by member else.
def _same(values):
    first = values[0]
    return all(np.array_equal(first, x) for x in values[1:])


def _stack(values):
    """A gain shared by all members stays (nv,); else stack to (N, nv)."""
    return values[0] if _same(values) else np.stack(values)


def _compiled_law(law, numpy_law):
    """Run ``law`` (a C kernel on (N, nv)) or, if it refuses, ``numpy_law``.

    Both make the same operations in the same order (controllers/*.py,
    ``_kernels.c``): the same bits whichever runs.
    """
    errors = _fast.KERNEL_INPUT_ERRORS

    def compiled(Q, V, QD, VD, AD, out):
        try:
            return law(Q, V, QD, VD, AD, out)
        except errors:
            return numpy_law(Q, V, QD, VD, AD, out)

    # Named after the law it computes (fidc, idc, ctsm), as without kernels.
    compiled.__name__ = numpy_law.__name__
    compiled.__qualname__ = numpy_law.__qualname__
    return compiled


def _batched_torque(controllers, n_threads):
    """Return ``torque(Q, V, QD, VD, AD, out) -> (N, nv)`` for the batch."""
    c0 = controllers[0]
    kind = type(c0)
    robot = c0.robot
    uniform = (
        kind in (FIDC, IDC, CTSM)
        and all(type(c) is kind and c.robot is robot for c in controllers)
        and robot.is_euclidean
    )
    if uniform and kind is FIDC:
        uniform = _same([c.a1 for c in controllers]) and _same(
            [c.a2 for c in controllers]
        )
    if uniform and kind is CTSM:
        uniform = _same([c.gamma for c in controllers]) and _same(
            [c.r for c in controllers]
        )
    if not uniform:
        return _member_torque(controllers)

    model = robot.model
    pool = pin.ModelPool(model, n_threads)
    rnea = pin.rneaInParallel
    damped = robot._has_damping
    D = robot.damping

    def finish(Q, V, A, out):
        # One RNEA per member, Eq. (1) with a_cmd, then + D v.
        rnea(n_threads, pool, Q.T, V.T, A.T, out.T)
        if damped:
            out += D * V
        return out

    # Each law repeats its controller's compute_torque operation for
    # operation (controllers/fidc.py, idc.py, ctsm.py), on (N, nv) arrays.
    if kind is FIDC:
        Kp = _stack([c.Kp for c in controllers])
        Kd = _stack([c.Kd for c in controllers])
        a1, a2 = c0._a1, c0._a2

        def fidc(Q, V, QD, VD, AD, out):
            E = Q - QD
            dE = V - VD
            A = (
                AD
                - copysign(Kp * fabs(E) ** a1, E)
                - copysign(Kd * fabs(dE) ** a2, dE)
            )
            return finish(Q, V, A, out)

        kernels = _fast.kernels
        if kernels is None:
            return fidc
        n = len(controllers) * robot.nv
        scratch = np.empty(5 * n)
        W, P, A = scratch[: 2 * n], scratch[2 * n : 4 * n], scratch[4 * n :]
        A2 = A.reshape(len(controllers), robot.nv)
        X = np.repeat([c0.a1, c0.a2], n)
        flags = c0._sqrt_flags
        law = kernels.fidc

        def fidc_compiled(Q, V, QD, VD, AD, out):
            # rnea=None: the kernel leaves a_cmd in A; one rneaInParallel.
            law(
                power,
                Q,
                QD,
                V,
                VD,
                AD,
                Kp,
                Kd,
                scratch,
                W,
                P,
                A,
                X,
                flags,
                None,
                None,
                None,
                None,
            )
            return finish(Q, V, A2, out)

        return _compiled_law(fidc_compiled, fidc)
    if kind is IDC:
        Kp = _stack([c.Kp for c in controllers])
        Kd = _stack([c.Kd for c in controllers])

        def idc(Q, V, QD, VD, AD, out):
            A = AD - Kp * (Q - QD) - Kd * (V - VD)
            return finish(Q, V, A, out)

        kernels = _fast.kernels
        if kernels is None:
            return idc
        A_idc = np.empty(len(controllers) * robot.nv)
        law_idc = kernels.idc

        def idc_compiled(Q, V, QD, VD, AD, out):
            law_idc(Q, QD, V, VD, AD, Kp, Kd, A_idc)
            return finish(Q, V, A_idc.reshape(Q.shape), out)

        return _compiled_law(idc_compiled, idc)
    beta = _stack([c.beta for c in controllers])
    k1 = _stack([c.k1 for c in controllers])
    k2 = _stack([c.k2 for c in controllers])
    ibg = _stack([c._inv_beta_gamma for c in controllers])
    gamma, tmg, r = c0.gamma, c0._two_minus_gamma, c0._r

    def ctsm(Q, V, QD, VD, AD, out):
        E = Q - QD
        dE = V - VD
        adE = fabs(dE)
        S = E + copysign(beta * adE**gamma, dE)
        A = AD - (
            copysign(ibg * adE**tmg, dE)
            + k1 * S
            + copysign(k2 * fabs(S) ** r, S)
        )
        return finish(Q, V, A, out)

    kernels = _fast.kernels
    if kernels is None:
        return ctsm
    n = len(controllers) * robot.nv
    W, P = np.empty(2 * n), np.empty(2 * n)
    S, WS, PS, A_c = (np.empty(n) for _ in range(4))
    X = np.concatenate(
        [np.tile(gamma, len(controllers)), np.tile(tmg, len(controllers))]
    )
    sqrt_r = c0._sqrt_r
    law_ctsm = kernels.ctsm

    def ctsm_compiled(Q, V, QD, VD, AD, out):
        law_ctsm(
            power,
            Q,
            QD,
            V,
            VD,
            AD,
            beta,
            ibg,
            k1,
            k2,
            W,
            P,
            S,
            WS,
            PS,
            A_c,
            X,
            r,
            sqrt_r,
        )
        return finish(Q, V, A_c.reshape(Q.shape), out)

    return _compiled_law(ctsm_compiled, ctsm)


def _member_torque(controllers):
    laws = [c.compute_torque for c in controllers]

    def member_torque(Q, V, QD, VD, AD, out):
        for i, law in enumerate(laws):
            out[i] = law(Q[i], V[i], QD[i], VD[i], AD[i])
        return out

    return member_torque


# ----------------------------------------------------------------------
# Plant: one abaInParallel per RK4 stage, or member by member for mimics.
def _batched_forward(plant, n, n_threads):
    """Return ``fd(Q, V, TAU) -> (N, nv)`` and the failed members.

    The function returns ``(A, bad)`` with ``bad`` a list of members whose
    mass matrix is not positive definite (only for mimic plants).
    """
    if plant.has_mimic and plant.nv == 2:
        return _mimic_2dof_forward(plant)
    if plant.has_mimic:
        single = plant._fd
        nv = plant.nv

        def fd_members(Q, V, TAU):
            A = np.zeros((Q.shape[0], nv))
            bad = []
            for i in range(Q.shape[0]):
                try:
                    A[i] = single(Q[i], V[i], TAU[i])
                except np.linalg.LinAlgError:
                    bad.append(i)
            return A, bad

        return fd_members
    pool = pin.ModelPool(plant.model, n_threads)
    aba = pin.abaInParallel
    damped = plant._has_damping
    D = plant.damping
    no_failure: list[int] = []

    def fd(Q, V, TAU):
        A = np.empty(V.shape)
        if damped:
            TAU = TAU - D * V
        aba(n_threads, pool, Q.T, V.T, TAU.T, A.T)
        return A, no_failure

    return fd


def _mimic_2dof_forward(plant):
    """Forward dynamics of N members of a 2-DOF mimic plant.

    CRBA and the nonlinear effects member by member (ABA refuses mimic
    joints and has no batched twin for them), then the closed-form 2x2
    solve of ``robot._solve_spd`` on all members at once: the same
    floating-point operations in the same order, so the same bits.
    """
    model, data = plant.model, plant.data
    nle = pin.nonLinearEffects
    if plant._crba_upper_only:

        def crba(model, data, q):
            return plant._crba(q)
    else:
        crba = pin.crba
    damped = plant._has_damping
    D = plant.damping

    def fd_mimic_2dof(Q, V, TAU):
        n = Q.shape[0]
        M = np.empty((n, 2, 2))
        H = np.empty((n, 2))
        for i in range(n):
            M[i] = crba(model, data, Q[i])
            H[i] = nle(model, data, Q[i], V[i])
        B = TAU - D * V - H if damped else TAU - H
        m00, m01, m10, m11 = M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1]
        det = m00 * m11 - m01 * m10
        ok = (m00 > 0.0) & (det > 0.0)
        det = np.where(ok, det, 1.0)
        b0, b1 = B[:, 0], B[:, 1]
        A = np.empty((n, 2))
        A[:, 0] = (m11 * b0 - m01 * b1) / det
        A[:, 1] = (m00 * b1 - m10 * b0) / det
        if ok.all():
            return A, []
        bad = np.flatnonzero(~ok).tolist()
        A[bad] = 0.0
        return A, bad

    return fd_mimic_2dof


def _euclidean_step():
    """Return the batched RK4 step for nq == nv: compiled where it can be.

    ``_kernels.rk4_stage`` and ``rk4_final`` on the (N, n) arrays: the
    operations of :func:`_rk4_euclidean`, in its order (same bits); that
    function itself without the kernels.
    """
    kernels = _fast.kernels
    if kernels is None:
        return _rk4_euclidean
    stage, final, empty = kernels.rk4_stage, kernels.rk4_final, np.empty
    errors = _fast.KERNEL_INPUT_ERRORS

    def rk4_compiled(plant, fd, q, v, tau, h):
        qs, v2, v3, v4, q_next, v_next = (empty(v.shape) for _ in range(6))
        hh, h6 = 0.5 * h, h / 6.0
        try:
            a1, b1 = fd(q, v, tau)
            stage(q, v, v, a1, qs, v2, hh)
            a2, b2 = fd(qs, v2, tau)
            stage(q, v, v2, a2, qs, v3, hh)
            a3, b3 = fd(qs, v3, tau)
            stage(q, v, v3, a3, qs, v4, h)
            a4, b4 = fd(qs, v4, tau)
            final(q, v, v2, v3, v4, a1, a2, a3, a4, q_next, v_next, h6)
        except errors:
            return _rk4_euclidean(plant, fd, q, v, tau, h)
        return q_next, v_next, b1 + b2 + b3 + b4

    return rk4_compiled


def _rk4_euclidean(plant, fd, q, v, tau, h):
    """Simulate's ``_rk4_euclidean`` on (N, n) arrays, op for op."""
    hh, h, h6, two = _rk4_constants(h)
    a1, b1 = fd(q, v, tau)
    v2 = v + hh * a1
    a2, b2 = fd(q + hh * v, v2, tau)
    v3 = v + hh * a2
    a3, b3 = fd(q + hh * v2, v3, tau)
    v4 = v + h * a3
    a4, b4 = fd(q + h * v3, v4, tau)
    q_next = q + h6 * (v + two * (v2 + v3) + v4)
    v_next = v + h6 * (a1 + two * (a2 + a3) + a4)
    return q_next, v_next, b1 + b2 + b3 + b4


def _rk4_lie_group(plant, fd, q, v, tau, h):
    """Simulate's ``_rk4_lie_group`` on (N, ·) arrays, op for op."""
    model, integrate = plant.model, pin.integrate

    def step(Q, DV):
        return np.array([integrate(model, x, d) for x, d in zip(Q, DV)])

    hh, h, h6, two = _rk4_constants(h)
    a1, b1 = fd(q, v, tau)
    v2 = v + hh * a1
    a2, b2 = fd(step(q, hh * v), v2, tau)
    v3 = v + hh * a2
    a3, b3 = fd(step(q, hh * v2), v3, tau)
    v4 = v + h * a3
    a4, b4 = fd(step(q, h * v3), v4, tau)
    q_next = step(q, h6 * (v + two * (v2 + v3) + v4))
    v_next = v + h6 * (a1 + two * (a2 + a3) + a4)
    return q_next, v_next, b1 + b2 + b3 + b4
