r"""Exponential RK4: the plant's step with its dissipation integrated exactly.

Eq. (1) as a first-order system in :math:`u = (q, \dot q)` is split, over
one step from :math:`(q_0, \dot q_0)`, into a linear part and the rest,

.. math:: \dot u = \mathcal L u + N(u), \qquad
          \mathcal L = \begin{pmatrix} 0 & I \\ 0 & -A \end{pmatrix},
          \qquad N(u) = \begin{pmatrix} 0 \\ a(q, \dot q) + A\dot q
          \end{pmatrix},

with :math:`a` the forward dynamics (damping and friction included) and
:math:`A = M(q_0)^{-1} D_{\text{eff}}(\dot q_0)` the dissipation linearised
at the start of the step (see :mod:`finite_time_ctrl._dissipation`): the
damping exactly, the friction by its local slope. The linear part is
integrated exactly and the rest by the fourth-order exponential
Runge–Kutta method of Cox and Matthews, "ETDRK4" ([CoxMatthews2002]_,
Eqs. (26)–(29)). Its functions of :math:`h\mathcal L` are, block
by block,

.. math:: \varphi_k(\tau\mathcal L) = \begin{pmatrix} I/k! &
          \tau\,\varphi_{k+1}(-\tau A) \\ 0 & \varphi_k(-\tau A)
          \end{pmatrix},

so the step needs :math:`\varphi_0 \dots \varphi_4` of :math:`-\tau A`
only, at :math:`\tau = h/2` and :math:`h`. Properties:

- **Stiff accuracy where it matters.** For a held torque on a
  configuration-independent, friction-free system the step is exact
  (:math:`N` is then constant): a velocity relaxing at :math:`\lambda h \gg
  1` reaches its terminal value, and the position its exact integral, in
  one step of any length. There is no stability bound on :math:`h\lambda`.
- **Order 4** in :math:`h` for smooth problems ([CoxMatthews2002]_;
  [HochbruckOstermann2010]_ on the order under stiffness): with
  :math:`A = 0` its weights are those of classical RK4. A test fits 4 on
  the paper's arm with damping at :math:`h\lambda` up to 4.6.
- **Friction.** The tanh model's slope changes by orders of magnitude
  across :math:`|\dot q| \approx v_s`; linearised at the start of each
  step, a velocity that enters that band within a step is integrated
  there with the slope of the step's start, and the order falls to about
  1 where velocities cross the band. The plant's accuracy on the stiff
  arms is measured in ``docs/real_robots.md``.

Configurations move on the joints' Lie groups by ``move(q, dq)`` from the
start of the step, each stage's tangent vector summed as in
:class:`~finite_time_ctrl.integrators.RK4`.
"""

from __future__ import annotations

from .._dissipation import linearisation, phis

#: The name of the step's twin in the compiled engine
#: (src/engine/exponential.cpp).
NAME = "exponential_rk4"


def exponential_rk4_step(robot, accel, move, q, v, tau, h):
    """Return (q, v) one exponential RK4 step ``h`` [s] later.

    Computed in the modal coordinates of A (where each function of A is a
    product by its values at the rates), back in joint coordinates for
    each evaluation of the dynamics.

    Args:
        robot: The simulated :class:`~finite_time_ctrl.Robot`, whose mass
            matrix, damping and friction give A.
        accel: The forward dynamics ``accel(q, v, tau)``, (N, nv).
        move: ``move(q, dq)`` moves configurations along tangent vectors.
        q: Configurations, shape (N, nq).
        v: Velocities, shape (N, nv) [rad/s].
        tau: Torques held over the step, shape (N, nv) [N m].
        h: The step [s].

    Returns:
        The configurations (N, nq) and velocities (N, nv) at the end.
    """
    spec = linearisation(robot, q, v)
    lam = spec.rates
    c = 0.5 * h
    p0c, p1c, p2c = phis(2, c * lam)
    p0h, p1h, p2h, p3h, p4h = phis(4, h * lam)
    modal, physical = spec.modal, spec.physical

    def rest(dq, y):
        """Modal N at (move(q, dq), w): modal(a) + lam * y, w = R y.

        ``dq`` and ``y`` are modal; returns the modal N and nothing else.
        """
        dq_j, w, a_w = physical(dq, y, lam * y)
        return modal(accel(move(q, dq_j), w, tau) + a_w)

    y0 = modal(v)
    n0 = modal(accel(q, v, tau)) + lam * y0
    # Stages a and b start from (q, v); stage c from a (Cox and Matthews).
    dq_v, v_half = c * p1c * y0, p0c * y0
    dq_a = dq_v + c * c * p2c * n0
    y_a = v_half + c * p1c * n0
    n_a = rest(dq_a, y_a)
    n_b = rest(dq_v + c * c * p2c * n_a, v_half + c * p1c * n_a)
    m = 2.0 * n_b - n0
    dq_c = dq_a + c * p1c * y_a + c * c * p2c * m
    n_c = rest(dq_c, p0c * y_a + c * p1c * m)
    n_ab = n_a + n_b
    dq = h * p1h * y0 + h * h * (
        (p2h - 3.0 * p3h + 4.0 * p4h) * n0
        + 2.0 * (p3h - 2.0 * p4h) * n_ab
        + (4.0 * p4h - p3h) * n_c
    )
    y = p0h * y0 + h * (
        (p1h - 3.0 * p2h + 4.0 * p3h) * n0
        + 2.0 * (p2h - 2.0 * p3h) * n_ab
        + (4.0 * p3h - p2h) * n_c
    )
    dq_j, v_next = physical(dq, y)
    return move(q, dq_j), v_next
