r"""The scalar error dynamics of Eq. (9), integrated to its finite end.

Per joint, with an exact model, FIDC's error obeys (Eq. 14)

.. math:: \dot x_1 = x_2, \qquad
          \dot x_2 = -k_p\,\mathrm{Sig}(x_1)^{a_1}
                     - k_d\,\mathrm{Sig}(x_2)^{a_2},

homogeneous of degree :math:`k = a_1 - 1` with weights
:math:`(r_1, r_2) = (2, a_1 + 1)` when :math:`a_2 = 2a_1/(1 + a_1)`. Its
solution reaches 0 at a finite time, approached through ever shorter time
scales. The integration here is in stages: each stage runs an adaptive
RK4 (error estimated by step doubling, measured in the homogeneous scale
of the current state so that the relative accuracy is the same at every
size) until the homogeneous norm :math:`\rho(x)` has fallen by
``SHRINK``, the crossing located by bisection. By homogeneity the stage
times shrink geometrically (:math:`T(\Delta_\varepsilon x) =
\varepsilon^{-k} T(x)`), so after enough stages the rest is summed as a
geometric series. Pure Python on floats: a few hundred thousand
evaluations of the right-hand side at most, well under a second.
"""

from __future__ import annotations

import math

from ..exceptions import SettingError, SimulationError

#: Factor by which the homogeneous norm falls per stage.
SHRINK = 0.1
#: Relative accuracy asked of each RK4 step, in the homogeneous scale.
RTOL = 1e-12
#: Stages at most (each divides the norm by 10: 1e-150 is far past any
#: double-precision tolerance).
MAX_STAGES = 150
#: Accepted steps per stage at most.
MAX_STEPS = 200_000


def _sig(x, a):
    return math.copysign(abs(x) ** a, x) if x != 0.0 else 0.0


class ScalarFIDC:
    """The right-hand side of Eq. (14) for one joint, and its integration.

    Args:
        kp: Position gain, > 0.
        kd: Velocity gain, > 0.
        a1: Position exponent in (0, 1).
        a2: Velocity exponent, ``2 a1 / (1 + a1)`` for homogeneity.
    """

    def __init__(self, kp, kd, a1, a2):
        """Keep the gains and the dilation's weights."""
        self.kp, self.kd, self.a1, self.a2 = (
            float(kp),
            float(kd),
            float(a1),
            float(a2),
        )
        self.r1, self.r2 = 2.0, self.a1 + 1.0

    def rhs(self, x1, x2):
        """Return (x1', x2')."""
        return x2, -self.kp * _sig(x1, self.a1) - self.kd * _sig(x2, self.a2)

    def norm(self, x1, x2):
        r"""Return the homogeneous norm :math:`\rho(x)` (weights r1, r2)."""
        return math.sqrt(
            abs(x1) ** (2.0 / self.r1) + abs(x2) ** (2.0 / self.r2)
        )

    def _rk4(self, x1, x2, h):
        k1 = self.rhs(x1, x2)
        k2 = self.rhs(x1 + 0.5 * h * k1[0], x2 + 0.5 * h * k1[1])
        k3 = self.rhs(x1 + 0.5 * h * k2[0], x2 + 0.5 * h * k2[1])
        k4 = self.rhs(x1 + h * k3[0], x2 + h * k3[1])
        return (
            x1 + h / 6.0 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0]),
            x2 + h / 6.0 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1]),
        )

    def _step(self, x1, x2, h):
        """Return the step-doubled RK4 step and its relative error."""
        half1, half2 = self._rk4(x1, x2, 0.5 * h)
        y1, y2 = self._rk4(half1, half2, 0.5 * h)
        z1, z2 = self._rk4(x1, x2, h)
        rho = max(self.norm(x1, x2), self.norm(y1, y2), 1e-300)
        err = (
            max(abs(y1 - z1) / rho**self.r1, abs(y2 - z2) / rho**self.r2)
            / 15.0
        )
        # Richardson: the doubled step plus its error estimate (order 5).
        return y1 + (y1 - z1) / 15.0, y2 + (y2 - z2) / 15.0, err

    def flow(self, x1, x2, rtol=RTOL, tol=None, record=None):
        """Return the time the solution from (x1, x2) takes to settle.

        Args:
            x1: Initial position error [rad].
            x2: Initial velocity error [rad/s].
            rtol: Relative accuracy of each step (homogeneous scale).
            tol: None: the time to reach 0 exactly. A number: the last
                time |x1| falls to ``tol`` (after which |x1| < tol).
            record: A list to which the accepted points (t, x1, x2) are
                appended, or None.

        Returns:
            The settling time [s].
        """
        if not (math.isfinite(x1) and math.isfinite(x2)):
            raise SettingError(
                f"the initial error must be finite; got e0={x1!r}, de0={x2!r}"
            )
        t = 0.0  # [s]
        rho = self.norm(x1, x2)
        if rho == 0.0:
            return 0.0
        last_in = None if tol is None or abs(x1) >= tol else 0.0
        stage_times = []
        # Time scale of the error dynamics at this size.
        h = 1e-3 * rho ** (1.0 - self.a1) / math.sqrt(self.kp)
        if record is not None:
            record.append((t, x1, x2))
        for _ in range(MAX_STAGES):
            target = SHRINK * rho
            t_stage = 0.0
            for _ in range(MAX_STEPS):
                y1, y2, err = self._step(x1, x2, h)
                if err > rtol:
                    h *= max(0.1, 0.9 * (rtol / err) ** 0.2)
                    continue
                reached = self.norm(y1, y2) <= target
                dt = h
                if reached:
                    dt, y1, y2 = self._locate(
                        x1, x2, h, lambda a, b: self.norm(a, b) - target
                    )
                if tol is not None and (abs(x1) >= tol) != (abs(y1) >= tol):
                    tc, _, _ = self._locate(
                        x1, x2, dt, lambda a, b: abs(a) - tol
                    )
                    last_in = t + tc if abs(y1) < tol else None
                t += dt
                t_stage += dt
                x1, x2 = y1, y2
                if record is not None:
                    record.append((t, x1, x2))
                h *= min(4.0, max(0.2, 0.9 * (rtol / max(err, 1e-300)) ** 0.2))
                if reached:
                    break
            else:
                raise SimulationError(
                    f"the settling-time integration of Eq. (14) (kp="
                    f"{self.kp!r}, kd={self.kd!r}, a1={self.a1!r}) took "
                    f"{MAX_STEPS} steps in one stage without the norm "
                    f"falling by {SHRINK}; loosen rtol (now {rtol!r})"
                )
            stage_times.append(t_stage)
            rho = self.norm(x1, x2)
            if rho == 0.0:
                break
            if len(stage_times) >= 3:
                q = stage_times[-1] / stage_times[-2]
                if 0.0 < q < 0.9:
                    tail = stage_times[-1] * q / (1.0 - q)
                    small = tol is None or rho**self.r1 < 1e-3 * tol
                    if small and tail < 1e-15 * t:
                        if tol is None:
                            return t + tail
                        return 0.0 if last_in is None else last_in
        if tol is None:
            return t
        return 0.0 if last_in is None else last_in

    def _locate(self, x1, x2, h, f):
        """Bisect the step length at which f(x(s)) changes sign."""
        lo, hi = 0.0, h
        f_lo = f(x1, x2)
        y = self._rk4(x1, x2, h)
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            ym = self._rk4(x1, x2, mid)
            if (f(*ym) > 0.0) == (f_lo > 0.0):
                lo = mid
            else:
                hi, y = mid, ym
        return hi, y[0], y[1]
