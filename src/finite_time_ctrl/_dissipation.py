r"""The linear part of a robot's dissipation and functions of it.

Damping and regularised Coulomb friction (see :mod:`finite_time_ctrl.robot`)
linearised about a velocity :math:`\dot q_0` act as the damping matrix

.. math:: D_{\text{eff}}(\dot q_0) = D + \operatorname{diag}\!\big(F_c\,
          \operatorname{sech}^2(\dot q_0 / v_s) / v_s\big),

the local slope of :math:`D\dot q + F_c\tanh(\dot q/v_s)`. Under it the
velocities relax as :math:`\dot v = -A v` with :math:`A = M^{-1}
D_{\text{eff}}`, which is similar to the symmetric positive semi-definite
:math:`S = L^{-1} D_{\text{eff}} L^{-T}` (:math:`M = L L^T`, Cholesky): with
:math:`S = U \Lambda U^T`,

.. math:: f(A) = L^{-T} U\, f(\Lambda)\, U^T L^T

for any scalar function :math:`f`, the eigenvalues :math:`\lambda \ge 0`
being the relaxation rates. The exponential plant and the sampled damping
compensation both evaluate the :math:`\varphi`-functions of exponential
integrators (Hochbruck and Ostermann 2010, [HochbruckOstermann2010]_),

.. math:: \varphi_0(z) = e^z, \qquad
          \varphi_{k+1}(z) = \frac{\varphi_k(z) - 1/k!}{z},
          \qquad \varphi_k(0) = \frac{1}{k!},

at :math:`z = -h\lambda`, through this decomposition.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin

#: Below this x the phi-functions come from the Taylor series of the last
#: one and the (stable) downward recurrence; above it from e^-x and the
#: upward recurrence, which cancels below it.
_SERIES_BELOW = 1.0
#: Terms of the series of phi_k: the first omitted, x^16 / (16 + k)!, is
#: below 5e-14 times 1/k! for x <= 1, and shrinks with k.
_SERIES_TERMS = 16
#: Arguments x beyond which e^-x (< 2e-22) is taken as 0.
_NEGLIGIBLE = 50.0
#: Inverse factorials 1/j!, j = 0 .. 24.
_INV_FACTORIAL = tuple(1.0 / math.factorial(j) for j in range(25))


def slopes(robot, V) -> np.ndarray:
    """Return the diagonal of D_eff at velocities V, shape (N, nv).

    Args:
        robot: The :class:`~finite_time_ctrl.Robot`.
        V: Velocities, shape (N, nv) [rad/s].
    """
    d = np.broadcast_to(robot.damping, V.shape).astype(float)
    fc = robot.coulomb_friction
    if np.any(fc != 0.0):
        vs = robot.coulomb_velocity
        # sech^2 x = 4 e^-2|x| / (1 + e^-2|x|)^2, which cannot overflow;
        # 0 beyond |x| = _NEGLIGIBLE / 2 (below 1e-21), never underflowing.
        a = np.abs(V / vs)
        t = np.exp(-2.0 * np.minimum(a, 0.5 * _NEGLIGIBLE))
        sech2 = np.where(2.0 * a > _NEGLIGIBLE, 0.0, 4.0 * t / (1.0 + t) ** 2)
        d = d + (fc / vs) * sech2
    return d


class Spectrum(NamedTuple):
    r"""The decomposition of :math:`A = M^{-1} D_{\text{eff}}` per member.

    ``rates`` (N, nv) are the eigenvalues of A (relaxation rates [1/s]);
    ``right`` = :math:`L^{-T} U` and ``left`` = :math:`U^T L^T`, each
    (N, nv, nv), so that :math:`f(A) x` = ``right @ (f(rates) * (left @
    x))``.
    """

    rates: np.ndarray
    right: np.ndarray
    left: np.ndarray

    def apply(self, f_rates, x) -> np.ndarray:
        """Return f(A) x for the values ``f_rates`` = f(rates), (N, nv)."""
        return self.physical(f_rates * self.modal(x))

    def modal(self, x) -> np.ndarray:
        """Return the modal coordinates ``left @ x`` of vectors (N, nv)."""
        return (self.left @ x[:, :, None])[:, :, 0]

    def physical(self, *ys):
        """Return ``right @ y`` for each modal vector y (N, nv) given.

        One product for all of them: an array for one, a tuple for more.
        """
        out = self.right @ np.stack(ys, axis=-1)
        if len(ys) == 1:
            return out[:, :, 0]
        return tuple(out[:, :, i] for i in range(len(ys)))


def spectrum(M, d) -> Spectrum:
    """Return the decomposition of ``M^-1 diag(d)`` for each member.

    Args:
        M: Mass matrices, shape (N, nv, nv), symmetric positive definite.
        d: Diagonal damping slopes, shape (N, nv), >= 0.

    Raises:
        numpy.linalg.LinAlgError: If a mass matrix is not positive
            definite.
    """
    L = np.linalg.cholesky(M)
    eye = np.broadcast_to(np.eye(M.shape[-1]), M.shape)
    Linv = np.linalg.solve(L, eye)
    LinvT = np.swapaxes(Linv, -1, -2)
    S = Linv @ (d[:, :, None] * LinvT)
    S = 0.5 * (S + np.swapaxes(S, -1, -2))  # symmetric to round-off
    rates, U = np.linalg.eigh(S)
    # S is positive semi-definite; a rate below 0 is round-off.
    rates = np.maximum(rates, 0.0)
    left = np.swapaxes(U, -1, -2) @ np.swapaxes(L, -1, -2)
    return Spectrum(rates, LinvT @ U, left)


def linearisation(robot, Q, V) -> Spectrum:
    """Return the decomposition of M(q)^-1 D_eff(v) for each member.

    A member whose mass matrix is not positive definite gets NaN rates
    (and so NaN wherever they are used): the loop reports it alone.

    Args:
        robot: The :class:`~finite_time_ctrl.Robot`.
        Q: Configurations, shape (N, nq).
        V: Velocities, shape (N, nv) [rad/s].
    """
    M = mass_matrices(robot, Q)
    d = slopes(robot, V)
    try:
        return spectrum(M, d)
    except np.linalg.LinAlgError:
        pass
    parts = []
    for i in range(Q.shape[0]):
        try:
            parts.append(spectrum(M[i : i + 1], d[i : i + 1]))
        except np.linalg.LinAlgError:
            eye = np.eye(robot.nv)[None]
            parts.append(Spectrum(np.full((1, robot.nv), np.nan), eye, eye))
    return Spectrum(*(np.concatenate(x) for x in zip(*parts)))


def mass_matrices(robot, Q) -> np.ndarray:
    """Return M(q) of each configuration, shape (N, nv, nv) (CRBA)."""
    crba, model, data = pin.crba, robot.model, robot.data
    return np.stack([crba(model, data, q) for q in Q])


def phis(k_max: int, x) -> list:
    r"""Return the list of :math:`\varphi_k(-x)`, k = 0 .. ``k_max``.

    Elementwise, for ``x >= 0``. Below ``x = 1``: the Taylor series
    :math:`\varphi_k(-x) = \sum_n (-x)^n / (n + k)!` of the last, then
    the downward recurrence :math:`\varphi_k = 1/k! - x\,\varphi_{k+1}`
    (which does not cancel there); above it the upward recurrence from
    :math:`e^{-x}`, :math:`\varphi_{k+1} = (1/k! - \varphi_k) / x`. At
    ``x = 0`` each value is exactly ``1/k!``.

    Args:
        k_max: The last index, an integer in [0, 8].
        x: The arguments :math:`h\lambda`, an array, >= 0.
    """
    x = np.asarray(x, dtype=float)
    small = x < _SERIES_BELOW
    xs = np.where(small, x, 0.0)
    # Horner's rule on the series of phi_kmax, from its last term.
    acc = np.full_like(xs, _INV_FACTORIAL[_SERIES_TERMS + k_max])
    for n in range(_SERIES_TERMS - 1, -1, -1):
        acc = _INV_FACTORIAL[n + k_max] - xs * acc
    low = [acc]
    for k in range(k_max - 1, -1, -1):
        low.append(_INV_FACTORIAL[k] - xs * low[-1])
    low.reverse()
    if small.all():
        return low
    xl = np.where(small, 1.0, x)
    # e^-x is below 2e-22 beyond x = _NEGLIGIBLE: 0 there, never a
    # subnormal number (products of which underflow).
    high = [
        np.where(xl > _NEGLIGIBLE, 0.0, np.exp(-np.minimum(xl, _NEGLIGIBLE)))
    ]
    for k in range(k_max):
        high.append((_INV_FACTORIAL[k] - high[-1]) / xl)
    return [np.where(small, a, b) for a, b in zip(low, high)]
