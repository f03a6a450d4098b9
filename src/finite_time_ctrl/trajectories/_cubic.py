"""Cubic splines with analytic first and second derivatives (C2)."""

from __future__ import annotations

import numpy as np


def cubic_moments(t, y, start_velocity=None, end_velocity=None):
    r"""Return the second derivatives at the knots of a cubic spline.

    The spline interpolates ``y`` at ``t`` and is twice continuously
    differentiable. An end with a given velocity is clamped; an end given
    ``None`` is natural (zero second derivative).

    Args:
        t: Knots, strictly increasing, shape (K,), K >= 2.
        y: Values, shape (K, n).
        start_velocity: Velocity at ``t[0]``, shape (n,), or None.
        end_velocity: Velocity at ``t[-1]``, shape (n,), or None.

    Returns:
        The moments :math:`S''(t_k)`, shape (K, n).
    """
    K = len(t)
    h = np.diff(t)
    slope = np.diff(y, axis=0) / h[:, None]
    # The tridiagonal system: sub[k] m[k-1] + diag[k] m[k] + sup[k] m[k+1]
    # = rhs[k]; sub[0] and sup[-1] are unused.
    sub = np.zeros(K)
    diag = np.empty(K)
    sup = np.zeros(K)
    rhs = np.zeros_like(y, dtype=float)
    sub[1:-1], sup[1:-1] = h[:-1], h[1:]
    diag[1:-1] = 2.0 * (h[:-1] + h[1:])
    rhs[1:-1] = 6.0 * (slope[1:] - slope[:-1])
    if start_velocity is None:
        diag[0] = 1.0
    else:
        diag[0], sup[0] = 2.0 * h[0], h[0]
        rhs[0] = 6.0 * (slope[0] - start_velocity)
    if end_velocity is None:
        diag[-1] = 1.0
    else:
        sub[-1], diag[-1] = h[-1], 2.0 * h[-1]
        rhs[-1] = 6.0 * (end_velocity - slope[-1])
    return solve_tridiagonal(sub, diag, sup, rhs)


def solve_tridiagonal(sub, diag, sup, rhs):
    r"""Solve a tridiagonal system by the Thomas algorithm, in O(K).

    Row ``k`` reads ``sub[k] x[k-1] + diag[k] x[k] + sup[k] x[k+1] =
    rhs[k]``. Without pivoting this is stable for a diagonally dominant
    matrix, which the spline's is: each interior row has
    :math:`2(h_{k-1} + h_k) > h_{k-1} + h_k`, a clamped end
    :math:`2h > h`, a natural end a unit row.

    Args:
        sub: Sub-diagonal, shape (K,); ``sub[0]`` is ignored.
        diag: Diagonal, shape (K,).
        sup: Super-diagonal, shape (K,); ``sup[-1]`` is ignored.
        rhs: Right-hand sides, shape (K, n).

    Returns:
        The solution, shape (K, n).
    """
    K = len(diag)
    c = np.empty(K)  # the eliminated super-diagonal
    x = np.array(rhs, dtype=float)
    c[0] = sup[0] / diag[0]
    x[0] /= diag[0]
    for k in range(1, K):
        pivot = diag[k] - sub[k] * c[k - 1]
        c[k] = sup[k] / pivot if k < K - 1 else 0.0
        x[k] = (x[k] - sub[k] * x[k - 1]) / pivot
    for k in range(K - 2, -1, -1):
        x[k] -= c[k] * x[k + 1]
    return x


def cubic_evaluate(t, y, m, ts):
    """Evaluate a cubic spline and its two derivatives.

    Args:
        t: Knots, shape (K,).
        y: Values at the knots, shape (K, n).
        m: Moments from :func:`cubic_moments`, shape (K, n).
        ts: Times inside ``[t[0], t[-1]]``, shape (N,).

    Returns:
        Values, first and second derivatives, each shape (N, n).
    """
    k = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, len(t) - 2)
    h = (t[k + 1] - t[k])[:, None]
    a = t[k + 1][:, None] - ts[:, None]  # time to the right knot
    b = ts[:, None] - t[k][:, None]  # time from the left knot
    m0, m1, y0, y1 = m[k], m[k + 1], y[k], y[k + 1]
    c0 = y0 / h - m0 * h / 6.0
    c1 = y1 / h - m1 * h / 6.0
    s = (m0 * a**3 + m1 * b**3) / (6.0 * h) + c0 * a + c1 * b
    ds = (-m0 * a**2 + m1 * b**2) / (2.0 * h) - c0 + c1
    dds = (m0 * a + m1 * b) / h
    return s, ds, dds
