r"""One-step predictive inversion: a law that knows its torque is held.

The machinery shared by :class:`~finite_time_ctrl.SampledFIDC` and
:class:`~finite_time_ctrl.ImplicitCTSM`, beyond [SuZheng2011]_. A
computed-torque law with feedback :math:`\ddot e = -F(e, \dot e)` is
sampled at :math:`t_k = kT` and its torque held over the period. At each
sample the law

1. advances the error by one **implicit** step of its own continuous
   error dynamics (the consistent discretization of Polyakov, Efimov and
   Brogliato 2019; the implicit sliding-mode schemes of Acary and
   Brogliato 2010 and Huber, Acary and Brogliato 2016): the velocity by
   implicit Euler, the position by the trapezoid,

   .. math:: \dot e_{k+1}^* = \dot e_k - T\,F(e_{k+1}^*,
             \dot e_{k+1}^*), \qquad e_{k+1}^* = e_k
             + \tfrac{T}{2}(\dot e_k + \dot e_{k+1}^*),

   the position rule being what a held acceleration does to a double
   integrator, so that the sampled plant can follow the step (with
   :math:`e_{k+1}^* = e_k + T\dot e_{k+1}^*` it cannot, and the
   transient slows by 7 % at 1 ms); one scalar, monotone equation per
   joint, solved by a safeguarded secant (Illinois) iteration;
2. chooses the torque, by a few Newton steps on the model's prediction
   of the period (the nominal robot stepped as the plant is), so that the
   predicted output :math:`y = e + \tfrac{T}{2}\dot e` at
   :math:`t_{k+1}` equals that target. Targeting :math:`e_{k+1}` alone
   leaves the sampled system a zero at :math:`z = -1` (the velocity error
   flips sign every period without decaying); :math:`y` moves it to
   :math:`z = 0`;
3. removes the velocity offset the hold itself forces: with the torque
   constant over a period and the error's jerk :math:`J` within it,
   :math:`e_k = 0` at every sample implies :math:`\dot e_k = J T^2/12`.
   That offset is not an error to correct; :math:`J` is estimated from
   the last two periods (the cubic through :math:`e, \dot e` at their
   ends) and the offset is taken out of :math:`\dot e_k` before step 1
   and put back into the target of step 2.

The reference at :math:`t_{k+1}` is extrapolated from the accelerations
of the last two samples (jerk and snap by differences), since the loop
gives the law the reference at :math:`t_k` only.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._checks import positive_number
from ..plants.pinocchio_plant import PinocchioPlant

#: Newton steps on the torque, at most (each one model prediction).
MAX_NEWTON = 6
#: Illinois iterations on the implicit Euler step, at most.
MAX_IMPLICIT = 200


class History(NamedTuple):
    """What a sampled-data law remembers of the last two periods.

    Arrays are (N, nv), rows per batch member; ``count`` is how many
    samples have been seen (0, 1, 2 or more), the same for every member.
    """

    count: int
    e1: np.ndarray  # e at t_{k-1}
    de1: np.ndarray  # de at t_{k-1}
    e2: np.ndarray  # e at t_{k-2}
    de2: np.ndarray  # de at t_{k-2}
    a1: np.ndarray  # reference acceleration at t_{k-1}
    a2: np.ndarray  # reference acceleration at t_{k-2}


class SampledData:
    r"""Mixin turning a computed-torque law into its sampled-data version.

    The class it is mixed into provides :meth:`acceleration` (the
    continuous law, whose feedback :math:`-F(e, \dot e)` is
    ``acceleration(e, de, 0)``) with :math:`F` non-decreasing in both
    arguments, which makes the implicit step a monotone scalar equation.
    ``__init__`` of the concrete class calls :meth:`_init_sampled`.
    """

    #: The sampled law cancels no estimated disturbance: its prediction
    #: is the nominal model's.
    compensates_disturbance = False

    def _init_sampled(self):
        #: The nominal robot stepped as the plant is (a
        #: :class:`~finite_time_ctrl.plants.PinocchioPlant` with its
        #: defaults): the model the law predicts each period with.
        self.prediction_plant = PinocchioPlant(self.robot)

    # -- the law's state ----------------------------------------------
    def init_state(self, n):
        """Return the empty history of ``n`` rollouts."""
        z = np.zeros((n, self.robot.nv))
        return History(0, z, z, z, z, z, z)

    def update_state(self, state, q, v, q_d, v_d, a_d, *, t=0.0, dt=None):
        """Return the history one period later (the period is the loop's).

        The history assumes one period throughout a rollout.
        """
        e, de = self.errors(q, v, q_d, v_d)
        return History(
            state.count + 1, e, de, state.e1, state.de1, a_d, state.a1
        )

    # -- the pieces ---------------------------------------------------
    def implicit_step(self, e, de, dt, atol=0.0):
        r"""Return one implicit step of the error dynamics, (e, de).

        Solves :math:`x' = \dot e - T\,F(e + \tfrac{T}{2}(\dot e + x'),
        x')` per joint and returns :math:`(e + \tfrac{T}{2}(\dot e + x'),
        x')`. The root is bracketed by :math:`\dot e` and :math:`\dot e -
        T F(e + T\dot e, \dot e)` because :math:`F` is non-decreasing in
        both arguments.

        Args:
            e: Position error, shape (..., nv) [rad].
            de: Velocity error, shape (..., nv) [rad/s].
            dt: The period T [s].
            atol: Absolute tolerance on the velocity [rad/s], a scalar or
                (..., nv): the iteration stops once the bracket (or the
                residual) is below it or the rounding level of the
                velocities, whichever is larger.
        """
        T = dt
        zero = np.zeros_like(e)

        def g(x):
            e_next = e + 0.5 * T * (de + x)
            return x - de - T * self.acceleration(e_next, x, zero)

        a = np.array(de, dtype=float)
        b = de + T * self.acceleration(e + T * de, de, zero)
        ga, gb = g(a), g(b)
        # Converged once g is at its rounding level (|de|, |x| and T F
        # each carry a few ulps) or the bracket has closed.
        tol = np.maximum(4e-16 * (np.abs(a) + np.abs(b - a)), atol)
        for _ in range(MAX_IMPLICIT):
            done = (np.abs(gb) <= tol) | (np.abs(b - a) <= tol)
            if done.all():
                break
            denom = gb - ga
            x = b - gb * (b - a) / np.where(denom != 0.0, denom, 1.0)
            x = np.where(done, b, x)
            gx = g(x)
            # Illinois: keep a bracket with g(a) g(b) <= 0.
            same = np.signbit(gx) == np.signbit(gb)
            ga = np.where(same, 0.5 * ga, gb)
            a = np.where(same, a, b)
            b, gb = x, gx
        x2 = np.where(np.abs(ga) < np.abs(gb), a, b)
        return e + 0.5 * T * (de + x2), x2

    def _reference_next(self, state, q_d, v_d, a_d, T):
        """Extrapolate the reference to t_{k+1}: (q_d, v_d, jerk avg)."""
        if state.count >= 2:
            snap = (a_d - 2.0 * state.a1 + state.a2) / T**2
            jerk = (a_d - state.a1) / T + 0.5 * T * snap
        elif state.count == 1:
            snap = np.zeros_like(a_d)
            jerk = (a_d - state.a1) / T
        else:
            snap = jerk = np.zeros_like(a_d)
        dq = T * (v_d + T * (a_d / 2 + T * (jerk / 6 + T * snap / 24)))
        v_next = v_d + T * (a_d + T * (jerk / 2 + T * snap / 6))
        if self.robot.is_euclidean:
            q_next = q_d + dq
        else:
            q_next = self.robot.integrate(q_d, dq)
        return q_next, v_next, jerk + 0.5 * T * snap

    def _hold_offset(self, state, e, de, T):
        """Return the hold-induced velocity offset J T^2/12 now and next."""
        if state.count == 0:
            z = np.zeros_like(e)
            return z, z
        j1 = _jerk(state.e1, state.de1, e, de, T)
        if state.count == 1:
            return j1 * T**2 / 12, j1 * T**2 / 12
        j2 = _jerk(state.e2, state.de2, state.e1, state.de1, T)
        # j1, j2 are J at the middles of the last two periods; the offset
        # at a sample is J there (to O(T^4)): extrapolate to t_k, t_k+1.
        return (3.0 * j1 - j2) * T**2 / 24, (5.0 * j1 - 3.0 * j2) * T**2 / 24

    # -- the law ------------------------------------------------------
    def batch_torques(
        self, q, v, q_d, v_d, a_d, state=None, *, t=0.0, dt=None, w=None
    ):
        """Return the torque whose predicted output meets the target.

        Raises:
            SettingError: If ``dt`` is not given: the law is the sampled
                loop's at that period.
        """
        T = positive_number(
            dt,
            "dt",
            "[s]",
            f", the control period {type(self).__name__} is held over "
            f"(torque(..., dt=T))",
        )
        if state is None:
            state = self.init_state(q.shape[0])
        e, de = self.errors(q, v, q_d, v_d)
        off_now, off_next = self._hold_offset(state, e, de, T)
        q_d1, v_d1, jerk = self._reference_next(state, q_d, v_d, a_d, T)
        # Positions round at 1e-16 |q|: a velocity finer than that over
        # T/2 cannot show in y.
        tol = 8e-16 * (1.0 + np.abs(q_d1).max(axis=-1, keepdims=True))
        e_star, de_star = self.implicit_step(e, de - off_now, T, tol / T)
        y_star = e_star + 0.5 * T * (de_star + off_next)
        u = a_d + 0.5 * T * jerk + (de_star - (de - off_now)) / T
        for _ in range(MAX_NEWTON):
            tau = self.robot.inverse_dynamics(q, v, u)
            q1, v1 = self.prediction_plant.step(q, v, tau, T)
            e1, de1 = self.errors(q1, v1, q_d1, v_d1)
            r = y_star - (e1 + 0.5 * T * de1)
            if np.all(np.abs(r) <= tol):
                break
            u = u + r / T**2
        else:
            tau = self.robot.inverse_dynamics(q, v, u)
        return tau


def _jerk(e0, de0, e1, de1, T):
    r"""Return the constant jerk of the cubic through two samples.

    With :math:`e(t) = e_0 + \dot e_0 t + a t^2/2 + J t^3/6` over one
    period, :math:`J = 6(\dot e_1 - \dot e_0)/T^2 - 12(e_1 - e_0 -
    T\dot e_0)/T^3`.
    """
    return 6.0 * (de1 - de0) / T**2 - 12.0 * (e1 - e0 - T * de0) / T**3
