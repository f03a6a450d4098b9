r"""Damping compensated for the sampled loop, not as if torque were continuous.

A computed-torque law (:class:`InverseDynamicsController`) cancels the
damping term :math:`D\dot q_k` of Eq. (1) at the sample. Over the period the
torque is held while the velocity moves, and the damping it meets changes
with it: the velocities relax at the rates :math:`\lambda` of
:math:`A = M^{-1}D`, and once :math:`\lambda T` is not small (URDF damping
written for Gazebo, regularised Coulomb friction near a reversal) the
commanded acceleration is not what the plant does over the period.
"""

from __future__ import annotations

from .._checks import positive_number
from .._dissipation import linearisation, phis
from .base import Controller, InverseDynamicsController

_WHERE = "SampledDampingCompensation"


class SampledDampingCompensation(Controller):
    r"""Compensate damping and friction for a torque held over the period.

    Over :math:`[t_k, t_k + T]` the wrapper's model of the robot is Eq. (1)
    with :math:`M`, :math:`C\dot q + g` frozen at the sample and the
    dissipation linearised at :math:`\dot q_k` (damping exactly, Coulomb
    friction by its local slope: :math:`A = M^{-1} D_{\text{eff}}`, see
    ``docs/real_robots.md``). Its exact solution under a held torque is, with
    :math:`u = M^{-1}(\tau - \mathrm{rnea}(q_k, \dot q_k, 0) - D\dot q_k -
    \tau_f(\dot q_k))` and the :math:`\varphi`-functions of exponential
    integrators,

    .. math:: \dot q(t_k + T) = \dot q_k + T\varphi_1(-TA)\,u, \qquad
              q(t_k + T) = q_k + T\dot q_k + T^2\varphi_2(-TA)\,u.

    The torque that makes the velocity after one period :math:`\dot q_k +
    T u_c`, for the wrapped law's commanded acceleration :math:`u_c`, is
    therefore

    .. math:: \tau = \mathrm{rnea}(q_k, \dot q_k, \Phi u_c) + D\dot q_k
              + \tau_f(\dot q_k), \qquad \Phi = \varphi_1(-TA)^{-1}
              = \phi(TA), \quad \phi(x) = \frac{x}{1 - e^{-x}},

    which is the plain law (:math:`\Phi = I`) as :math:`\lambda T \to 0`.
    With it the position after the period is :math:`q_k + T\dot q_k +
    T^2\beta(TA) u_c`, :math:`\beta = \varphi_2/\varphi_1`,
    :math:`\beta(x) = 1/(1 - e^{-x}) - 1/x`, where the reference advances
    by :math:`T\dot q_d + \tfrac12 T^2 \ddot q_d`: a damped joint reaches
    its new velocity early in the period and overshoots. The law is
    therefore given the reference velocity :math:`\dot q_d - T(\beta(TA) -
    \tfrac12)\ddot q_d`, which makes both agree along the reference
    (:math:`\beta(0) = \tfrac12`: no shift without damping).

    **What it assumes.** The wrapped law's robot is the plant's damping and
    friction, exactly: :math:`\Phi` grows as :math:`\lambda T` for
    :math:`\lambda T \gg 1`, so a relative error :math:`\epsilon` in the
    model's damping becomes a torque error :math:`\epsilon\,\lambda T` times
    the commanded one: on stiffly damped arms a model damping a few per
    cent off costs orders of magnitude of accuracy or diverges
    (``docs/real_robots.md`` has the figures). Beyond
    [SuZheng2011]_, whose plant has no damping; the exact discretization
    of the linear part is the zero-order-hold equivalent of a linear
    system ([FranklinPowell1998]_).

    T is the period the loop runs at. An estimated disturbance ``w`` is
    cancelled with the commanded acceleration, before :math:`\Phi`.

    Args:
        inner: The compensated law, an :class:`InverseDynamicsController`
            whose torque is the inherited computed-torque law (its
            :meth:`~InverseDynamicsController.acceleration` is used).

    Raises:
        TypeError: If ``inner`` is not such a law.
    """

    parameter_names = ("inner",)
    compensates_disturbance = True
    #: Its C++ twin in the engine (src/engine/sampled.cpp), which reads
    #: the twin of the wrapped law.
    engine_name = "sampled_damping"

    def __init__(self, inner):
        """Check the compensated law (see the class docstring)."""
        if not isinstance(inner, InverseDynamicsController) or (
            type(inner).batch_torques
            is not InverseDynamicsController.batch_torques
        ):
            raise TypeError(
                f"{_WHERE} wraps a computed-torque law whose torque is "
                f"InverseDynamicsController's (FIDC, IDC, CTSM); got "
                f"{type(inner).__name__}, which computes its own torque"
            )
        super().__init__(inner.robot)
        self.inner = inner

    def init_state(self, n):
        """Return the compensated law's initial state."""
        return self.inner.init_state(n)

    def update_state(self, state, q, v, q_d, v_d, a_d, *, t=0.0, dt=None):
        """Return the compensated law's state one period later."""
        return self.inner.update_state(state, q, v, q_d, v_d, a_d, t=t, dt=dt)

    @property
    def gains(self):
        """The compensated law's gains."""
        return self.inner.gains

    @property
    def label(self) -> str:
        """The compensated law's label (names tables, figures and files)."""
        return self.inner.label

    def batch_torques(
        self, q, v, q_d, v_d, a_d, state=None, *, t=0.0, dt=None, w=None
    ):
        """Return the compensated torques of a batch, shape (N, nv).

        Raises:
            SettingError: If ``dt`` is not given (the compensation is the
                sampled loop's at that period).
        """
        robot, inner = self.robot, self.inner
        T = positive_number(
            dt, "dt", "[s]", f", the control period {_WHERE} compensates for"
        )
        if not robot.has_dissipation:
            return inner.batch_torques(
                q, v, q_d, v_d, a_d, state, t=t, dt=T, w=w
            )
        spec = linearisation(robot, q, v)
        _, p1, p2 = phis(2, T * spec.rates)
        e, de = inner.errors(q, v, q_d, v_d)
        beta = p2 / p1
        shift = T * (spec.apply(beta, a_d) - 0.5 * a_d)
        u = inner.acceleration(e, de + shift, a_d)
        if w is not None:
            u = u - w
        return robot.inverse_dynamics(q, v, spec.apply(1.0 / p1, u))
