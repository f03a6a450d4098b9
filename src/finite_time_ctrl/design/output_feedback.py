r"""Gains of output-feedback FIDC for a settling time, given the sensors.

:class:`~finite_time_ctrl.OutputFeedbackFIDC` has two parts to design
(docs/real_sensors.md, "Design rules"):

* the law, :math:`(K_p, K_d)` per joint: FIDC's design for the settling
  time T* of the exact-model error (:func:`fidc_gains_for`) with the
  exponent :math:`a_1 = 1 + 2d` the observer's degree d imposes;
* the observer. Its bandwidth :math:`\omega` must keep the observer
  faster than the law when the model is wrong. With the plant's inertia
  :math:`M_{jj}/\beta_j` against the model's :math:`M_{jj}`, the lumped
  disturbance contains :math:`(\beta_j - 1)` times the commanded
  acceleration, which contains :math:`-\hat w`: the linear observer's
  polynomial :math:`(s + \omega)^3` becomes :math:`(s + \omega)^3 -
  (1 - \beta_j)\omega^3`, whose slowest root is :math:`-\omega f_j`,
  :math:`f_j = 1 - (1 - \beta_j)^{1/3}` for :math:`\beta_j < 1` (a heavier
  plant). The rule keeps that root at :math:`\omega_s = c_s / T^*` on
  every joint, :math:`\omega_j = \omega_s / f_j`, for the worst
  :math:`\beta_j` of the stated uncertainty (masses up by a fraction, a
  payload at the tip). The injection's scale :math:`\rho` is a quarter
  of the sensors' standard deviation :math:`\sigma` (noise and the
  quantization step over :math:`\sqrt{12}`): above :math:`\rho` the
  homogeneous injection is weaker than the linear one, so noise is not
  amplified by the gain that the finite-time convergence needs below it.

:data:`SEPARATION` (:math:`c_s`) and :data:`RHO_PER_SIGMA` are the one
calibration, made on the paper's arm (docs/real_sensors.md). The
bandwidth trades noise for tracking: :func:`noise_spread` gives the
standard deviations the sensors' noise leaves on the estimates of the
linear observer at that bandwidth, growing as :math:`\omega^{1/2}`,
:math:`\omega^{3/2}` and :math:`\omega^{5/2}` for q, v and w.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import positive_number
from ..controllers import OutputFeedbackFIDC
from ..estimators import observer_gains
from ..estimators.homogeneous_observer import observer_degree
from ..exceptions import GainError, SettingError
from ..mismatch import perturbed
from ..tip_frame import tip_frame
from .fidc_gains import FIDCDesign, fidc_gains_for

#: :math:`c_s = \omega_s T^*`: the paper's arm under 20 % more mass
#: (:math:`\beta = 1/1.2`, f = 0.4497) with omega = 20 rad/s and the law
#: that settles its 0.05 rad initial error to 1e-3 rad in T* = 0.6416 s
#: (Kp = 25, Kd = 10.3, a1 = 0.8): 0.4497 * 20 * 0.6416.
SEPARATION = 5.7704
#: :math:`\rho / \sigma`.
RHO_PER_SIGMA = 0.25
#: :math:`\rho` of exact sensors (sigma = 0) [rad]: the scale of the
#: tracking errors a finite-time tail is wanted below.
RHO_EXACT = 1e-5
#: Default damping shape :math:`\zeta = k_d / k_p^{(2 - a_2)/2}` of the
#: law: the paper's arm tuning, 10.3 / 25^(5/9).
DAMPING = 1.72268


@dataclass(frozen=True)
class OutputFeedbackDesign:
    r"""Output-feedback FIDC gains designed for a settling time and sensors.

    Attributes:
        law: The state-feedback design (Kp, Kd, the predicted settling).
        degree: The observer's degree d (a1 = 1 + 2 d).
        omega: The observer's bandwidth per joint, (nv,) [rad/s].
        rho: The injection's scale per joint, (nv,) [rad].
        sigma: The sensors' standard deviation [rad].
        inertia_ratio: The worst model-to-plant inertia ratio per joint,
            (nv,): :math:`\beta_j`.
        slowest_pole: :math:`\omega_s` [rad/s].
    """

    law: FIDCDesign
    degree: float
    omega: np.ndarray
    rho: np.ndarray
    sigma: float
    inertia_ratio: np.ndarray
    slowest_pole: float

    @property
    def gains(self) -> dict:
        """The gains as ``ftc track --gains`` and the law take them."""
        return {
            "Kp": [float(x) for x in self.law.Kp],
            "Kd": [float(x) for x in self.law.Kd],
            "degree": float(self.degree),
            "omega": [float(x) for x in self.omega],
            "rho": [float(x) for x in self.rho],
        }

    def controller(self, robot) -> OutputFeedbackFIDC:
        """Return the law of these gains on ``robot``."""
        return OutputFeedbackFIDC(robot, **self.gains)


def sensor_sigma(noise: float = 0.0, counts=None) -> float:
    r"""Return the sensors' standard deviation :math:`\sigma` [rad].

    :math:`\sqrt{\sigma_n^2 + s^2/12}`, the noise's and a uniform
    quantization error's of step :math:`s = 2\pi/\text{counts}`.

    Raises:
        SettingError: If ``noise`` is negative or ``counts`` not >= 1.
    """
    if not (isinstance(noise, (int, float)) and noise >= 0):
        raise SettingError(f"noise must be >= 0 [rad]; got noise={noise!r}")
    var = float(noise) ** 2
    if counts is not None:
        if not (isinstance(counts, (int, float)) and counts >= 1):
            raise SettingError(
                f"counts must be >= 1 (per revolution); got counts={counts!r}"
            )
        var += (2.0 * math.pi / counts) ** 2 / 12.0
    return math.sqrt(var)


def inertia_ratios(
    robot, q, *, mass_uncertainty=0.2, payload=0.0, payload_frame=None
):
    r"""Return :math:`\beta_j = M_{jj}/M'_{jj}` at ``q``, (nv,).

    :math:`M'` is the mass matrix of the robot with every mass and inertia
    scaled by :math:`1 + ` ``mass_uncertainty`` and ``payload`` [kg] at
    ``payload_frame`` (default the tip).

    Raises:
        SettingError: If the uncertainty is below -1 or the payload < 0.
    """
    if not (
        isinstance(mass_uncertainty, (int, float)) and mass_uncertainty > -1
    ):
        raise SettingError(
            f"mass_uncertainty must be a fraction > -1; got "
            f"mass_uncertainty={mass_uncertainty!r}"
        )
    if not (isinstance(payload, (int, float)) and payload >= 0):
        raise SettingError(
            f"payload must be >= 0 [kg]; got payload={payload!r}"
        )
    frame = payload_frame or tip_frame(robot)
    plant = perturbed(
        robot,
        mass_scale=1.0 + float(mass_uncertainty),
        payload=(float(payload), frame) if payload else None,
    )
    return np.diag(robot.mass_matrix(q)) / np.diag(plant.mass_matrix(q))


def slowest_root_fraction(beta):
    r"""Return f with the slowest observer root at :math:`-f\omega`.

    The roots of :math:`(s + \omega)^3 - (1 - \beta)\omega^3`: for
    :math:`\beta \le 1` the real one, :math:`f = 1 - (1 - \beta)^{1/3}`;
    for :math:`\beta > 1` the complex pair's real part,
    :math:`f = 1 - (\beta - 1)^{1/3}/2`.
    """
    beta = np.asarray(beta, dtype=float)
    return np.where(
        beta <= 1.0,
        1.0 - np.cbrt(1.0 - np.minimum(beta, 1.0)),
        1.0 - 0.5 * np.cbrt(np.maximum(beta, 1.0) - 1.0),
    )


def output_feedback_gains_for(
    robot,
    trajectory,
    q0,
    v0=None,
    *,
    settling_time: float,
    noise: float = 0.0,
    counts=None,
    mass_uncertainty: float = 0.2,
    payload: float = 0.0,
    payload_frame: str | None = None,
    degree: float = -0.1,
    damping: float = DAMPING,
    tol: float = 1e-3,
) -> OutputFeedbackDesign:
    r"""Return output-feedback FIDC gains by the rules of the module.

    Args:
        robot: The nominal robot.
        trajectory: The reference; its start gives the initial error.
        q0: Initial configuration, shape (nq,).
        v0: Initial velocity, shape (nv,); zero if omitted.
        settling_time: T* > 0 [s]: the law's exact-model error settles to
            ``tol`` by then (Eq. (9) with :math:`a_1 = 1 + 2d`).
        noise: Standard deviation of the position noise [rad], >= 0.
        counts: Encoder counts per revolution, or None (not quantized).
        mass_uncertainty: How much heavier the plant may be, a fraction.
        payload: The heaviest payload at ``payload_frame`` [kg], >= 0.
        payload_frame: A frame of the robot; default its tip.
        degree: d in [-1/3, 0).
        damping: The law's shape :math:`k_d / k_p^{(2 - a_2)/2} > 0`.
        tol: The position tolerance of T* [rad], > 0 (None: exactly zero,
            which a degree near 0 reaches only with stiff gains).

    Raises:
        SettingError: If a setting is out of range or the uncertainty
            leaves no observer root (an inertia ratio <= 0).
        GainError: If ``degree`` is not in [-1/3, 0) or ``damping`` not > 0.
    """
    T_star = positive_number(settling_time, "settling_time", "[s]")
    try:
        d = observer_degree(degree)
    except SettingError as err:
        raise GainError(str(err)) from None
    if d == 0.0:
        raise GainError(
            "degree must be < 0 for a settling time (degree 0 is linear: "
            "exponential, not finite-time); got degree=0"
        )
    law = fidc_gains_for(
        robot,
        trajectory,
        q0,
        v0,
        settling_time=T_star,
        a1=1.0 + 2.0 * d,
        damping=damping,
        tol=tol,
    )
    q_start = np.asarray(q0, dtype=float)
    beta = inertia_ratios(
        robot,
        q_start,
        mass_uncertainty=mass_uncertainty,
        payload=payload,
        payload_frame=payload_frame,
    )
    f = slowest_root_fraction(beta)
    if not np.all(f > 0):
        j = int(np.argmax(~(f > 0)))
        raise SettingError(
            f"the stated uncertainty makes joint {j}'s plant inertia "
            f"{1 / beta[j]:.3g} times the model's: no observer bandwidth "
            f"keeps its disturbance estimate stable; state a smaller "
            f"uncertainty"
        )
    omega_s = SEPARATION / T_star
    sigma = sensor_sigma(noise, counts)
    rho = RHO_PER_SIGMA * sigma if sigma > 0 else RHO_EXACT
    return OutputFeedbackDesign(
        law=law,
        degree=d,
        omega=omega_s / f,
        rho=np.full(robot.nv, rho),
        sigma=sigma,
        inertia_ratio=beta,
        slowest_pole=omega_s,
    )


def noise_spread(omega, sigma: float, dt: float) -> np.ndarray:
    r"""Return the noise's standard deviation on q, v, w estimates, (3, nv).

    For the linear observer (degree 0) at bandwidth ``omega`` and period
    ``dt`` under white position noise of standard deviation ``sigma``:
    the error :math:`\varepsilon_k = A\varepsilon_{k-1} - K n_k`,
    :math:`A = (I - KH)\Phi`, has the stationary covariance P of
    :math:`P = APA^T + \sigma^2 KK^T` (solved by fixed-point doubling).

    Args:
        omega: Bandwidth per joint, (nv,) [rad/s].
        sigma: Noise standard deviation [rad].
        dt: Control period [s].
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    K = observer_gains.discrete_gains(omega, dt, 3)
    Phi = observer_gains.flow(dt, 3)
    out = np.empty((3, omega.size))
    for j in range(omega.size):
        k = K[:, j : j + 1]
        A = (np.eye(3) - k @ np.eye(3)[:1]) @ Phi
        P = sigma**2 * (k @ k.T)
        Ak = A
        for _ in range(60):  # P_{2m} = P_m + A^m P_m A^m^T
            P = P + Ak @ P @ Ak.T
            Ak = Ak @ Ak
            if np.abs(Ak).max() < 1e-30:
                break
        out[:, j] = np.sqrt(np.diag(P))
    return out


__all__ = [
    "DAMPING",
    "OutputFeedbackDesign",
    "RHO_PER_SIGMA",
    "SEPARATION",
    "inertia_ratios",
    "noise_spread",
    "output_feedback_gains_for",
    "sensor_sigma",
    "slowest_root_fraction",
]
