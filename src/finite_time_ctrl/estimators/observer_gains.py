r"""Gains of the homogeneous observer: continuous, and per control period.

Per joint the observer estimates the chain :math:`x = (q, \dot q, w)`
(or :math:`(q, \dot q)` without a disturbance channel) of the double
integrator :math:`\ddot q = a + w`, whose period-T flow is

.. math:: \Phi(T) = e^{AT}, \qquad A = \text{the shift}
          (x_1' = x_2,\ x_2' = x_3)

(exact: :math:`\Phi` is a polynomial in T). Its continuous-time gains
:math:`l_i` place the linear observer's n poles at :math:`-\omega`:
:math:`s^n + l_1 s^{n-1} + \dots + l_n = (s + \omega)^n`. The discrete
gains K of the correction :math:`\hat x_k = \hat x_k^- + K
(y_k - \hat q_k^-)` place the poles of the linear (degree 0) error
dynamics :math:`\varepsilon_k = (I - K H)\Phi\,\varepsilon_{k-1}` at
:math:`z = e^{-\omega T}`, exactly (Ackermann's formula on the pair
:math:`(\Phi, H\Phi)`): the linear observer is the continuous one
sampled, not an Euler approximation of it.
"""

from __future__ import annotations

import math

import numpy as np


def continuous_gains(omega: np.ndarray, n: int) -> np.ndarray:
    r"""Return :math:`l_1 \dots l_n` of :math:`(s + \omega)^n`, (n, nv).

    Args:
        omega: The pole :math:`\omega` per joint, (nv,) [rad/s].
        n: Observer order, 2 or 3.
    """
    return np.array([math.comb(n, i) * omega**i for i in range(1, n + 1)])


def flow(T: float, n: int) -> np.ndarray:
    """Return the double integrator's chain flow over T, (n, n)."""
    return np.array(
        [
            [
                T ** (j - i) / math.factorial(j - i) if j >= i else 0.0
                for j in range(n)
            ]
            for i in range(n)
        ]
    )


def discrete_gains(omega: np.ndarray, T: float, n: int) -> np.ndarray:
    r"""Return the correction gains K per joint, shape (n, nv).

    The poles of :math:`(I - K H)\Phi(T)` are all :math:`e^{-\omega T}`.

    Args:
        omega: The pole per joint, (nv,) [rad/s].
        T: The control period [s].
        n: Observer order, 2 or 3.
    """
    Phi = flow(T, n)
    C = Phi[0]  # H Phi
    observability = np.array(
        [C @ np.linalg.matrix_power(Phi, i) for i in range(n)]
    )
    last = np.linalg.solve(observability, np.eye(n)[:, -1])
    out = np.empty((n, omega.shape[0]))
    eye = np.eye(n)
    for j, w in enumerate(omega):
        z = math.exp(-w * T)
        p = np.linalg.matrix_power(Phi - z * eye, n)  # (x - z)^n at Phi
        out[:, j] = p @ last
    return out


def implicit_gains(K: np.ndarray, omega: np.ndarray, T: float) -> np.ndarray:
    r"""Return the matrix G of the implicit correction, (n, n, nv).

    The implicit correction is :math:`\Delta \hat x = G\,\psi(s)` with
    :math:`s` the innovation after the correction, G upper triangular and
    non-negative. Two conditions fix it:

    * at degree 0 (:math:`\psi(s) = s`, so :math:`s = e^-/(1 +
      (G\mathbf 1)_1)`) it is the explicit correction:
      :math:`G\mathbf 1 / (1 + (G\mathbf 1)_1) = K`;
    * its last column :math:`g = G_{:,n}/G_{1n}` is the correction of the
      regime where the last injection is set-valued (d = -1/3) and s = 0:
      there the error map is the linear :math:`(I - g H)\Phi`, whose
      eigenvalues are put at 0 (the position estimate meets the
      measurement) and :math:`e^{-\omega T}`. With the columns of a held
      injection integrated exactly (:math:`g \propto (T^2/6, T/2, 1)`)
      one of them is :math:`-2 - \sqrt 3`: that regime would diverge and
      the observer chatter between the two, as [Seeber2024]_ shows of
      earlier implicit discretizations of Levant's differentiator.

    The second column of the three-state G has the held-injection shape
    :math:`(T/2, 1, 0)`.

    Args:
        K: Explicit gains, (n, nv).
        omega: The pole per joint, (nv,) [rad/s].
        T: The control period [s].
    """
    n, nv = K.shape
    target = K / (1.0 - K[0])  # G 1 for each joint, (n, nv)
    z = np.exp(-omega * T)
    G = np.zeros((n, n, nv))
    if n == 2:
        b = (1.0 - z) / T  # (I - g H) Phi has eigenvalues 0, z
        G[0, 1] = target[1] / b
        G[1, 1] = target[1]
        G[0, 0] = target[0] - G[0, 1]
        return G
    # n == 3: eigenvalues 0, z, z.
    b = (1.0 - z) * (3.0 + z) / (2.0 * T)
    c = (1.0 - z) ** 2 / T**2
    G[0, 2] = target[2] / c
    G[1, 2] = b * G[0, 2]
    G[2, 2] = target[2]
    G[1, 1] = target[1] - G[1, 2]
    G[0, 1] = 0.5 * T * G[1, 1]
    G[0, 0] = target[0] - G[0, 1] - G[0, 2]
    return G


def exponents(degree: float, n: int) -> np.ndarray:
    r"""Return the injection exponents :math:`1 + i d`, i = 1..n, (n,)."""
    return 1.0 + degree * np.arange(1, n + 1)
