"""An independent closed-form model of the paper's arm, Eq. (15).

Written from the paper's formulas with numpy only, so that tests can check
Pinocchio's M, C, g and the controllers against it.
"""

from __future__ import annotations

import numpy as np

P = (8.77, 0.51, 0.76, 0.62, 74.48, 6.174)


def mass_matrix(q):
    p1, p2, p3, p4, _, _ = P
    c2 = np.cos(q[1])
    return np.array([[p1 + 2 * p2 * c2, p3 + p2 * c2], [p3 + p2 * c2, p4]])


def coriolis_matrix(q, v):
    p2 = P[1]
    s2 = np.sin(q[1])
    return np.array(
        [
            [-p2 * s2 * v[1], -p2 * s2 * (v[0] + v[1])],
            [p2 * s2 * v[0], 0.0],
        ]
    )


def mass_matrix_dot(q, v):
    """dM/dt along v, differentiated by hand from Eq. (15)."""
    p2 = P[1]
    s2 = np.sin(q[1])
    return np.array(
        [
            [-2 * p2 * s2 * v[1], -p2 * s2 * v[1]],
            [-p2 * s2 * v[1], 0.0],
        ]
    )


def gravity(q):
    p5, p6 = P[4], P[5]
    return np.array(
        [
            p5 * np.sin(q[0]) + p6 * np.sin(q[0] + q[1]),
            p6 * np.sin(q[0] + q[1]),
        ]
    )


def sig(x, a):
    """Eq. (6) written element by element with Python's math."""
    return np.array([abs(xi) ** a * np.sign(xi) for xi in x])


def fidc(q, v, qd, vd, ad, Kp, Kd, a1, a2):
    e, de = q - qd, v - vd
    u = ad - Kp * sig(e, a1) - Kd * sig(de, a2)
    return mass_matrix(q) @ u + coriolis_matrix(q, v) @ v + gravity(q)


def idc(q, v, qd, vd, ad, Kp, Kd):
    e, de = q - qd, v - vd
    u = ad - Kp * e - Kd * de
    return mass_matrix(q) @ u + coriolis_matrix(q, v) @ v + gravity(q)


def ctsm(q, v, qd, vd, ad, beta, gamma, k1, k2, r):
    e, de = q - qd, v - vd
    s = (
        e + beta * sig(de, gamma[0])
        if np.all(gamma == gamma[0])
        else (e + beta * np.array([sig([d], g)[0] for d, g in zip(de, gamma)]))
    )
    bracket = (
        np.array(
            [sig([d], 2 - g)[0] / (b * g) for d, g, b in zip(de, gamma, beta)]
        )
        + k1 * s
        + k2 * sig(s, r)
    )
    M = mass_matrix(q)
    return M @ ad + coriolis_matrix(q, v) @ v + gravity(q) - M @ bracket


def cfpd_plus(q, v, qd, vd, ad, Kp, Kd, a1, a2):
    e, de = q - qd, v - vd
    return (
        -Kp * sig(e, a1)
        - Kd * sig(de, a2)
        + mass_matrix(q) @ ad
        + coriolis_matrix(q, v) @ vd
        + gravity(q)
    )
