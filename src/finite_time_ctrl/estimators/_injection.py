r"""The homogeneous output injection, explicit and implicit.

The injection of the i-th state is :math:`\psi_i(\varepsilon) = \rho\,
\mathrm{Sig}(\varepsilon/\rho)^{\alpha_i}`, :math:`\alpha_i = 1 + i d`,
equal to :math:`\varepsilon` at :math:`|\varepsilon| = \rho` (and
everywhere when d = 0). At :math:`\alpha_i = 0` (the last state of the
degree-:math:`-1/3` observer, Levant's differentiator) it is the
set-valued :math:`\rho\,\mathrm{sgn}(\varepsilon)`, any value in
:math:`[-\rho, \rho]` at 0.

* explicit: :math:`\Delta\hat x = K \psi(e^-)`, :math:`e^-` the
  innovation before the correction (sgn(0) = 0);
* implicit: :math:`\Delta\hat x = G \psi(s)`, :math:`s = e^- - (G
  \psi(s))_1` the innovation after it, after the implicit treatment of
  set-valued terms of [AcaryBrogliato2010]_: the scalar equation has
  one solution per joint (its left side is odd and increasing in s), and
  where :math:`|e^-|` is within the
  jump :math:`G_{1n}\rho` of a set-valued last term, s = 0 exactly and
  that term takes the value that makes it so, rather than switching sign
  each period.
"""

from __future__ import annotations

import numpy as np

#: Exponents below this are the set-valued sign (alpha = 1 + 3 d = 0 at
#: d = -1/3, up to the round-off of 1 + 3 * (-1/3)).
_SIGN = 1e-12
#: Newton iterations at most (each at least halves the bracket).
_ITERATIONS = 60


def psi(e, rho, alpha):
    r"""Return :math:`\rho\,\mathrm{Sig}(e/\rho)^{\alpha}`, sgn(0) = 0.

    Args:
        e: Innovations, (N, nv) [rad].
        rho: Scale per joint, (nv,) [rad].
        alpha: Exponent >= 0.
    """
    if alpha < _SIGN:
        return rho * np.sign(e)
    return rho * np.copysign(np.abs(e / rho) ** alpha, e)


def explicit(e, K, rho, alphas) -> list:
    """Return the corrections ``K_i psi_i(e)`` of every state, n of (N, nv).

    Args:
        e: Innovations before the correction, (N, nv) [rad].
        K: Gains, (n, nv).
        rho: Scale per joint, (nv,) [rad].
        alphas: Exponents, (n,).
    """
    return [K[i] * psi(e, rho, a) for i, a in enumerate(alphas)]


def implicit(e, G, rho, alphas) -> list:
    r"""Return the corrections :math:`G \psi(s)`, n of (N, nv).

    Solves :math:`s + \sum_j G_{1j} \psi_j(s) = e` per entry by Newton's
    method kept inside a bracket (bisection where a step leaves it).

    Args:
        e: Innovations before the correction, (N, nv) [rad].
        G: Gains, (n, n, nv), non-negative.
        rho: Scale per joint, (nv,) [rad].
        alphas: Exponents, (n,), decreasing, only the last may be 0.
    """
    n = len(alphas)
    c = G[0]  # (n, nv): the corrections' effect on the position
    set_valued = alphas[-1] < _SIGN
    smooth = range(n - 1) if set_valued else range(n)
    b = np.abs(e)
    jump = c[-1] * rho if set_valued else np.zeros_like(rho)
    target = np.maximum(b - jump, 0.0)  # |s| + sum of smooth terms
    u = _solve(target, c, rho, alphas, smooth)
    sign = np.sign(e)
    values = [sign * rho * (u / rho) ** alphas[j] for j in smooth]
    if set_valued:
        # |e| <= jump: s = 0 and the sign term is whatever makes it so.
        inside = target == 0.0
        last = np.where(inside, e / c[-1], sign * rho)
        values.append(last)
    return [sum(G[i, j] * values[j] for j in range(n)) for i in range(n)]


def _solve(target, c, rho, alphas, smooth):
    """Return u >= 0 with u + sum_j c_j rho (u/rho)^alpha_j = target.

    The left side is increasing and concave in u, so Newton's method
    converges from either side once it is near; a step that leaves the
    bracket is replaced by bisection. Stops where the residual is at the
    round-off of ``target``.
    """
    lo = np.zeros_like(target)
    hi = target.copy()  # every term is >= 0, so u <= target
    u = target / (1.0 + sum(c[j] for j in smooth))  # the linear solution
    tol = 4e-16 * target
    for _ in range(_ITERATIONS):
        r = u / rho
        f = u - target
        df = np.ones_like(u)
        for j in smooth:
            f = f + c[j] * rho * r ** alphas[j]
            with np.errstate(divide="ignore"):
                df = df + c[j] * alphas[j] * np.where(
                    r > 0, r ** (alphas[j] - 1.0), np.inf
                )
        done = np.abs(f) <= tol
        if np.all(done):
            break
        lo = np.where(f < 0, u, lo)
        hi = np.where(f > 0, u, hi)
        step = u - f / df
        inside = (step >= lo) & (step <= hi) & (step != u)
        u = np.where(done, u, np.where(inside, step, 0.5 * (lo + hi)))
    return u
