"""The default plant: a Robot's dynamics, Eq. (1), by a fixed-step method."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .. import integrators
from ..exceptions import SettingError
from ..robot import Robot

#: Most substeps a period may take; above it the plant refuses the period.
MAX_SUBSTEPS = 10_000

#: Fraction of the integrator's real stability bound the automatic
#: substeps keep ``h * rate`` under (RK4: 0.72 * 2.78 = 2).
_STABILITY_MARGIN = 0.72


class PinocchioPlant:
    r"""A :class:`~finite_time_ctrl.Robot` simulated by Pinocchio.

    Each control period is ``substeps`` steps of the integrator (RK4 by
    default) on Eq. (1), the torque held over the period. The forward
    dynamics is ABA (``abaInParallel`` for a batch), or a solve of CRBA for
    mimic joints; configurations move on the joints' Lie groups
    (Pinocchio's ``integrate``) where nq != nv.

    Args:
        robot: The simulated robot.
        substeps: Integrator steps per control period, an integer >= 1;
            ``None`` picks the fewest for which the fastest dissipation
            mode, damping and regularised Coulomb friction (rate
            :meth:`~finite_time_ctrl.Robot.dissipation_rate`), stays within
            the integrator's stability interval with a margin, ``h * rate <=
            0.72 * bound`` (2 for RK4).
        integrator: ``"rk4"``, ``"midpoint"``, ``"euler"`` or an
            :class:`~finite_time_ctrl.integrators.Integrator`.

    Raises:
        TypeError: If ``robot`` is not a Robot.
        SettingError: If ``substeps`` is not an integer in
            [1, MAX_SUBSTEPS] or the integrator is unknown.
    """

    def __init__(
        self, robot: Robot, substeps: int | None = None, *, integrator="rk4"
    ):
        """Check the settings (see the class docstring)."""
        if not isinstance(robot, Robot):
            raise TypeError(
                f"PinocchioPlant simulates a finite_time_ctrl.Robot; got "
                f"{type(robot).__name__} (use finite_time_ctrl.load_robot)"
            )
        if substeps is not None:
            substeps = _check_substeps(substeps)
        self.robot = robot
        self.integrator = integrators.get(integrator)
        self._substeps = substeps
        self._rate = None  # the damping rate, computed on first need
        self._move = np.add if robot.is_euclidean else robot.integrate

    @property
    def nq(self) -> int:
        """Size of the configuration."""
        return self.robot.nq

    @property
    def nv(self) -> int:
        """Size of the velocity."""
        return self.robot.nv

    def substeps(self, dt: float) -> int:
        """Return the integrator steps per control period ``dt`` [s].

        Raises:
            SettingError: If the automatic count exceeds MAX_SUBSTEPS.
        """
        if self._substeps is not None:
            return self._substeps
        if self._rate is None:
            self._rate = self.robot.dissipation_rate()
        bound = _STABILITY_MARGIN * self.integrator.real_stability_bound
        n = max(1, math.ceil(self._rate * dt / bound))
        if n > MAX_SUBSTEPS:
            raise SettingError(
                f"the damping and friction of {self.robot.name!r} relax "
                f"velocities at "
                f"{self._rate:.3g} 1/s: dt={dt:g} s would need {n} "
                f"substeps, more than MAX_SUBSTEPS={MAX_SUBSTEPS}; lower "
                f"dt, or check the URDF's <dynamics damping> and friction "
                f"(a larger Robot.coulomb_velocity makes friction softer)"
            )
        return n

    def step(self, q, v, tau, dt):
        """Return (q, v) one period ``dt`` later, shapes (N, nq), (N, nv)."""
        n = self.substeps(dt)
        h = dt / n
        accel, move, method = (
            self.robot._forward_dynamics,
            self._move,
            (self.integrator.step),
        )
        for _ in range(n):
            q, v = method(accel, move, q, v, tau, h)
        return q, v

    def diagnose(self, q, v, tau, dt):
        """Say why a member's step failed, or None if it just diverged.

        Repeats the step of one member (rows (1, ·)) and reports a mass
        matrix that stopped being positive definite at a finite state.
        """
        found = []
        robot = self.robot

        def accel(Q, V, T):
            A = robot._forward_dynamics(Q, V, T)
            finite = np.isfinite(Q).all() and np.isfinite(V).all()
            if finite and np.isfinite(T).all() and np.isnan(A).any():
                found.append(True)
            return A

        n = self.substeps(dt)
        for _ in range(n):
            q, v = self.integrator.step(accel, self._move, q, v, tau, dt / n)
            if found:
                return (
                    "the plant's mass matrix stopped being positive definite"
                )
        return None

    def __repr__(self) -> str:
        """Show the robot, substeps and integrator."""
        return (
            f"PinocchioPlant({self.robot!r}, substeps={self._substeps}, "
            f"integrator={self.integrator.name!r})"
        )


def _check_substeps(substeps) -> int:
    if isinstance(substeps, bool) or not isinstance(
        substeps, numbers.Integral
    ):
        raise SettingError(
            f"substeps must be an integer in [1, {MAX_SUBSTEPS}] or None "
            f"(automatic); got substeps={substeps!r}"
        )
    if not 1 <= substeps <= MAX_SUBSTEPS:
        raise SettingError(
            f"substeps must be an integer in [1, {MAX_SUBSTEPS}] or None "
            f"(automatic); got substeps={substeps}"
        )
    return int(substeps)
