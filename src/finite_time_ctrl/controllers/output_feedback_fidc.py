"""Output-feedback FIDC: finite-time tracking from measured positions alone."""

from __future__ import annotations

from .._sig import sig
from ..estimators.homogeneous_observer import HomogeneousObserver
from ..exceptions import GainError, SettingError
from ..gains import diagonal_gain
from .base import InverseDynamicsController

_WHERE = "OutputFeedbackFIDC, docs/real_sensors.md"


class OutputFeedbackFIDC(InverseDynamicsController):
    r"""FIDC on the estimates of a homogeneous observer, one degree for both.

    Beyond [SuZheng2011]_, whose Eq. (7) reads the exact state. The law is
    Eq. (7) at the estimates :math:`(\hat q, \hat v)` of its
    :class:`~finite_time_ctrl.estimators.HomogeneousObserver`, minus the
    estimated lumped disturbance :math:`\hat w`:

    .. math::
        \tau = \mathrm{rnea}\big(\hat q, \hat v,\ \ddot q_d
               - K_p \mathrm{Sig}(\hat e)^{a_1}
               - K_d \mathrm{Sig}(\dot{\hat e})^{a_2} - \hat w\big)
               + D\hat v,
        \qquad a_1 = 1 + 2d, \quad a_2 = \frac{1 + 2d}{1 + d}

    where d in [-1/3, 0] is the observer's degree: the exponents are
    FIDC's homogeneous pair (:math:`a_2 = 2a_1/(1 + a_1)`) with
    :math:`a_1` tied to the observer, so that law, observer and
    disturbance estimate form one error system homogeneous of degree d
    with weights (1, 1 + d) for :math:`(\hat e, \dot{\hat e})` and (1,
    1 + d, 1 + 2d) for the observer's errors of
    :math:`(q, \dot q, w)` (docs/real_sensors.md). For d < 0 and an
    exact model the error reaches zero in finite time; under a constant
    lumped disturbance too, since the observer's error dynamics does not
    depend on the law (the observer is driven by the commanded
    acceleration) and reaches zero first. d = 0 is IDC with a linear
    extended state observer.

    It never reads a measured velocity. Its observer is the estimator the
    loop runs when none is given (:meth:`default_estimator`); another
    estimator may be given instead.

    Declarations (state feedback, exact model, continuous time):
    homogeneity degree d with weights (1, 1 + d); finite time for d < 0.

    Args:
        robot: Nominal robot model (the law's and the observer's).
        Kp: Position gain, positive diagonal: scalar, (nv,) or (nv, nv).
        Kd: Velocity gain, positive diagonal.
        degree: d, in [-1/3, 0].
        omega: The observer's bandwidth [rad/s], > 0, one or per joint.
        rho: The observer's injection scale [rad], > 0, one or per joint.
        disturbance: Whether the observer estimates (and the law cancels)
            the lumped disturbance.
        discretization: The observer's correction, ``"explicit"`` or
            ``"implicit"``.

    Raises:
        GainError: If a gain or an observer setting is out of range.
    """

    compensates_disturbance = True
    gain_names = ("Kp", "Kd", "degree", "omega", "rho")
    parameter_names = (*gain_names, "disturbance", "discretization")
    cli_name = "ofidc"
    #: Its C++ twin in the engine (src/engine/laws.cpp): FIDC's
    #: acceleration at the exponents of ``degree``; its observer's twin is
    #: the estimator's (src/engine/estimators.cpp).
    engine_name = "ofidc"
    label = "OF-FIDC"
    #: The paper's arm's tuning for 12-bit encoders or 1e-4 rad of noise,
    #: 20 % more mass and 2 N m (docs/real_sensors.md); ``ftc design
    #: --controller ofidc`` designs them for other arms and sensors.
    default_gains = {
        "Kp": 25.0,
        "Kd": 10.3,
        "degree": -0.1,
        "omega": 20.0,
        "rho": 1e-4,
    }
    gain_help = (
        "Kp=25 Kd=10.3 degree=-0.1 (a1 = 1 + 2 degree) omega=20 rad/s "
        "rho=1e-4 rad; reads positions only (its own observer)"
    )

    def __init__(
        self,
        robot,
        *,
        Kp,
        Kd,
        degree=-0.1,
        omega=20.0,
        rho=1e-4,
        disturbance=True,
        discretization="explicit",
    ):
        """Validate the gains, build the observer (see the class docstring)."""
        super().__init__(robot)
        self.Kp = diagonal_gain(Kp, robot.nv, "Kp", _WHERE)
        self.Kd = diagonal_gain(Kd, robot.nv, "Kd", _WHERE)
        try:
            observer = HomogeneousObserver(
                robot,
                omega,
                degree=degree,
                rho=rho,
                disturbance=disturbance,
                discretization=discretization,
            )
        except SettingError as err:
            raise GainError(f"{err} ({_WHERE})") from None
        self.observer = observer
        self.degree = observer.degree
        self.omega = observer.omega
        self.rho = observer.rho
        self.disturbance = observer.disturbance
        self.discretization = observer.discretization
        self.homogeneity_degree = self.degree
        self.homogeneity_weights = (1.0, 1.0 + self.degree)
        self.finite_time = self.degree < 0

    @property
    def a1(self):
        """The position exponent, 1 + 2 d."""
        return 1.0 + 2.0 * self.degree

    @property
    def a2(self):
        """The velocity exponent, (1 + 2 d) / (1 + d) = 2 a1 / (1 + a1)."""
        return (1.0 + 2.0 * self.degree) / (1.0 + self.degree)

    def default_estimator(self):
        """Return the law's :class:`HomogeneousObserver`."""
        return self.observer

    def acceleration(self, e, de, a_d):
        r"""Return the commanded acceleration, (..., nv).

        .. math:: \ddot q_d - K_p \mathrm{Sig}(e)^{a_1}
                  - K_d \mathrm{Sig}(\dot e)^{a_2}
        """
        return a_d - self.Kp * sig(e, self.a1) - self.Kd * sig(de, self.a2)
