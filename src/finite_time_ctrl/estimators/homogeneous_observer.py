r"""A homogeneous extended state observer: q, v and w from positions alone."""

from __future__ import annotations

import numbers

import numpy as np

from .._checks import per_joint
from ..exceptions import SettingError
from . import _injection, observer_gains
from .base import Estimate, Estimator

_WHERE = "HomogeneousObserver"
#: The discretizations of the correction.
DISCRETIZATIONS = ("explicit", "implicit")


class HomogeneousObserver(Estimator):
    r"""Position, velocity and lumped disturbance from measured positions.

    Beyond [SuZheng2011]_, whose law reads the exact state. Per joint the
    nominal model the law acts on is a double integrator,
    :math:`\ddot q = a + w`, with :math:`a` the acceleration the law
    commanded (its torque through the nominal forward dynamics at the
    estimates, so the model's structure is used, not just its order) and
    :math:`w` the lumped error of the model: mass and payload mismatch,
    friction, disturbances, what the actuator stages did to the torque.
    The observer of degree :math:`d \in [-1/3, 0]`

    .. math::
        \dot{\hat q} &= \hat v + l_1 \psi_1(\varepsilon) \\
        \dot{\hat v} &= a + \hat w + l_2 \psi_2(\varepsilon) \\
        \dot{\hat w} &= l_3 \psi_3(\varepsilon)

    :math:`\varepsilon = q_m \ominus \hat q`, :math:`\psi_i(\varepsilon) =
    \rho\,\mathrm{Sig}(\varepsilon/\rho)^{1 + i d}`, is homogeneous of
    degree d with weights (1, 1 + d, 1 + 2 d) for the errors of
    :math:`(\hat q, \hat v, \hat w)`: the homogeneous observers of
    [AndrieuPralyAstolfi2008]_ and, for d < 0, finite-time observers
    ([PerruquettiFloquetMoulay2008]_). d = 0 is the linear extended state
    observer; d = -1/3 is the robust exact differentiator of
    [Levant2003]_ with the model as input. The gains :math:`l_i` put the
    linear observer's poles at :math:`-\omega`; at :math:`|\varepsilon| =
    \rho` the injection is the linear one, below :math:`\rho` it is
    stronger, above it weaker. Without the disturbance channel the
    observer is the first two rows, with exponents :math:`1 + d, 1 + 2d`.

    Discretized per control period T: the prediction is the exact flow of
    the double integrator under the held acceleration (so a noiseless
    measurement of that model is tracked without error); the correction
    with gains that put the degree-0 observer's poles at
    :math:`e^{-\omega T}` exactly (see :mod:`.observer_gains`), applied
    to the innovation before it (``"explicit"``) or, solved for, after it
    (``"implicit"``, after [AcaryBrogliato2010]_: chattering-free where
    the injection is set-valued, d = -1/3).

    The first estimate is the first measurement, at rest, with no
    disturbance. It reads no velocity: measured velocities, if any, are
    ignored.

    Args:
        robot: The nominal robot (its forward dynamics turns the law's
            torque into the commanded acceleration).
        omega: :math:`\omega`, the linear observer's bandwidth [rad/s],
            > 0, a number or one per joint.
        degree: d, in [-1/3, 0].
        rho: :math:`\rho`, the injection's scale [rad], > 0, a number or
            one per joint.
        disturbance: Whether to estimate w (three states per joint) or not
            (two).
        discretization: ``"explicit"`` or ``"implicit"``.

    Raises:
        SettingError: If a setting is out of range.
    """

    cli_name = "homogeneous_observer"
    #: Its C++ twin in the engine (src/engine/estimators.cpp), which reads
    #: the gains of :meth:`correction_gains` at the loop's period.
    engine_name = "homogeneous_observer"
    parameter_names = (
        "omega",
        "degree",
        "rho",
        "disturbance",
        "discretization",
    )
    needs_velocity = False

    def __init__(
        self,
        robot,
        omega=20.0,
        *,
        degree=-0.1,
        rho=1e-4,
        disturbance=True,
        discretization="explicit",
    ):
        """Check the settings (see the class docstring)."""
        super().__init__(robot)
        nv = robot.nv
        self.omega = _positive(omega, nv, "omega", "[rad/s]")
        self.degree = observer_degree(degree)
        self.rho = _positive(rho, nv, "rho", "[rad]")
        if not isinstance(disturbance, (bool, np.bool_)):
            raise SettingError(
                f"{_WHERE}: disturbance must be True or False; got "
                f"disturbance={disturbance!r}"
            )
        self.disturbance = bool(disturbance)
        if discretization not in DISCRETIZATIONS:
            raise SettingError(
                f"{_WHERE}: discretization must be one of "
                f"{', '.join(DISCRETIZATIONS)}; got "
                f"discretization={discretization!r}"
            )
        self.discretization = discretization
        self.estimates_disturbance = self.disturbance
        self.order = 3 if self.disturbance else 2
        self.exponents = observer_gains.exponents(self.degree, self.order)
        self.exponents.flags.writeable = False

    # ------------------------------------------------------------------
    @property
    def homogeneity_degree(self) -> float:
        """Degree d of the continuous-time observer error dynamics."""
        return self.degree

    @property
    def homogeneity_weights(self) -> tuple[float, ...]:
        """Weights (1, 1 + d[, 1 + 2 d]) of the errors of q, v[, w]."""
        return tuple(1.0 + i * self.degree for i in range(self.order))

    def gains(self) -> np.ndarray:
        r"""Return the continuous-time gains :math:`l_i`, (n, nv)."""
        return observer_gains.continuous_gains(self.omega, self.order)

    def injection(self, e) -> np.ndarray:
        r"""Return :math:`l_i \psi_i(e)` of the continuous observer.

        Shape (n, N, nv).

        The output injection of the continuous-time equations above: the
        observer's error obeys :math:`\dot\varepsilon = A\varepsilon -
        l\,\psi(\varepsilon_1) + (0, \dots, \dot w)`.

        Args:
            e: Innovations :math:`q_m \ominus \hat q`, (N, nv) [rad].
        """
        gain = self.gains()
        return np.stack(
            [
                gain[i] * _injection.psi(e, self.rho, a)
                for i, a in enumerate(self.exponents)
            ]
        )

    def check_period(self, dt):
        r"""Refuse a period at which the correction's gains are not positive.

        The gains are positive for every omega * dt up to where the poles
        :math:`e^{-\omega T}` underflow (omega * dt in the tens), far past
        any useful bandwidth.

        Raises:
            SettingError: If omega * dt is too large for the period.
        """
        K, G = self._gains(dt)
        with np.errstate(invalid="ignore"):
            bad = ~np.isfinite(K).all(0) | ~(K > 0).all(0) | ~(K[0] < 1)
            if G is not None:
                bad |= ~np.isfinite(G).all((0, 1)) | ~(G >= 0).all((0, 1))
        if np.any(bad):
            j = int(np.argmax(bad))
            raise SettingError(
                f"{_WHERE}: omega={float(self.omega[j])!r} rad/s on joint "
                f"{j} is too fast for dt={dt!r} s (omega * dt = "
                f"{float(self.omega[j]) * dt:.3g}): the "
                f"{self.discretization} correction's gains are not "
                f"positive; lower omega or the period"
            )

    def correction_gains(self, dt) -> np.ndarray:
        r"""Return the gains of the correction at the period ``dt``.

        K (n, nv) of the explicit correction :math:`\Delta\hat x = K
        \psi(e^-)`, or G (n, n, nv) of the implicit one :math:`\Delta\hat
        x = G \psi(s)` (:mod:`.observer_gains`): constants of the period,
        made once per period (what the engine's twin is given).

        Args:
            dt: The control period [s].
        """
        K, G = self._gains(dt)
        return K if G is None else G

    def init_state(self, n):
        """Return no estimate yet: the first measurement starts it."""
        return None

    def estimate(self, y, tau, state, *, t, dt):
        """Predict with the commanded acceleration, correct with y.q."""
        r = self.robot
        if state is None:
            n = y.q.shape[0]
            zero = np.zeros((n, r.nv))
            w = zero.copy() if self.disturbance else None
            return Estimate(y.q, zero, w), (y.q, zero, w)
        q, v, w = state
        a = (
            np.zeros_like(v)
            if tau is None
            else r.forward_dynamics(q, v, tau, on_singular="nan")
        )
        if w is not None:
            a = a + w
        q_pred = r.integrate(q, dt * v + (0.5 * dt * dt) * a)
        v_pred = v + dt * a
        innovation = r.difference(q_pred, y.q)
        K, G = self._gains(dt)
        if G is None:
            c = _injection.explicit(innovation, K, self.rho, self.exponents)
        else:
            c = _injection.implicit(innovation, G, self.rho, self.exponents)
        q = r.integrate(q_pred, c[0])
        v = v_pred + c[1]
        if w is not None:
            w = w + c[2]
        return Estimate(q, v, w), (q, v, w)

    def _gains(self, dt):
        """Return (K, G or None) at the period dt, made once per period."""
        cache = self.__dict__.get("_at_period")
        if cache is None or cache[0] != dt:
            # At omega * dt in the tens the poles exp(-omega dt) underflow
            # and K_1 rounds to 1: check_period refuses the inf and NaN.
            with np.errstate(divide="ignore", invalid="ignore"):
                K = observer_gains.discrete_gains(self.omega, dt, self.order)
                G = None
                if self.discretization == "implicit":
                    G = observer_gains.implicit_gains(K, self.omega, dt)
            cache = self._keep("_at_period", (dt, K, G))
        return cache[1], cache[2]


def observer_degree(degree) -> float:
    """Return an observer degree d after checking it lies in [-1/3, 0].

    Raises:
        SettingError: If it does not.
    """
    if (
        isinstance(degree, bool)
        or not isinstance(degree, numbers.Real)
        or not -1.0 / 3.0 - 1e-12 <= degree <= 0.0
    ):
        raise SettingError(
            f"degree must lie in the closed interval [-1/3, 0] (0: the "
            f"linear observer, -1/3: Levant's differentiator); got "
            f"degree={degree!r}"
        )
    return max(float(degree), -1.0 / 3.0)


def _positive(value, nv, name, unit):
    arr = per_joint(value, nv, name, _WHERE, unit)
    if not np.all(arr > 0):
        i = int(np.argmax(~(arr > 0)))
        raise SettingError(
            f"{_WHERE}: {name} must be > 0 {unit} on every joint; got "
            f"{name}[{i}]={float(arr[i])!r}"
        )
    return arr


__all__ = ["DISCRETIZATIONS", "HomogeneousObserver", "observer_degree"]
