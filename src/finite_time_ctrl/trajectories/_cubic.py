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
    A = np.zeros((K, K))
    b = np.zeros_like(y)
    for k in range(1, K - 1):
        A[k, k - 1] = h[k - 1]
        A[k, k] = 2.0 * (h[k - 1] + h[k])
        A[k, k + 1] = h[k]
        b[k] = 6.0 * (slope[k] - slope[k - 1])
    if start_velocity is None:
        A[0, 0] = 1.0
    else:
        A[0, 0], A[0, 1] = 2.0 * h[0], h[0]
        b[0] = 6.0 * (slope[0] - start_velocity)
    if end_velocity is None:
        A[-1, -1] = 1.0
    else:
        A[-1, -2], A[-1, -1] = h[-1], 2.0 * h[-1]
        b[-1] = 6.0 * (end_velocity - slope[-1])
    return np.linalg.solve(A, b)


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
