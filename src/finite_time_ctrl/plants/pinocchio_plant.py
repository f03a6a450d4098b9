"""The default plant: a Robot's dynamics, Eq. (1), by a fixed-step method."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .. import integrators
from .._dissipation import linearisation
from ..exceptions import SettingError
from ..robot import Robot
from ._exponential import NAME as EXPONENTIAL_RK4
from ._exponential import exponential_rk4_step

#: Most substeps a period may take; above it the plant refuses the period.
MAX_SUBSTEPS = 10_000

#: Longest step the automatic substeps of the implicit mode take [s]: an
#: accuracy bound, not a stability one (the exponential step has none);
#: docs/real_robots.md compares it with converged explicit rollouts.
EXPONENTIAL_STEP = 1e-3

#: Largest ``h * rate`` at which the ``"auto"`` mode takes explicit RK4
#: steps: there RK4's relative error on the fastest dissipation mode is
#: below 0.25^5 / 120 = 8e-6 per step. Above it, exponential RK4.
AUTO_EXPONENTIAL = 0.25

#: Fraction of the integrator's real stability bound the automatic
#: substeps keep ``h * rate`` under (RK4: 0.72 * 2.78 = 2).
_STABILITY_MARGIN = 0.72


class PinocchioPlant:
    r"""A :class:`~finite_time_ctrl.Robot` simulated by Pinocchio.

    Each control period is ``substeps`` steps of the integrator on Eq. (1),
    the torque held over the period. The forward dynamics is ABA
    (``abaInParallel`` for a batch), or a solve of CRBA for mimic joints;
    configurations move on the joints' Lie groups (Pinocchio's
    ``integrate``) where nq != nv.

    Damping and Coulomb friction (``dissipation``) are integrated in one of
    two ways, chosen per mode:

    - exponential RK4 ([CoxMatthews2002]_, "ETDRK4"; module
      ``finite_time_ctrl.plants._exponential``), which integrates the
      dissipation linearised at the start of each step exactly (the damping
      exactly, the friction by its local slope) and the rest to order 4.
      It has no stability bound on the relaxation rates, so its automatic
      substeps come from accuracy alone: steps of at most
      ``EXPONENTIAL_STEP`` = 1 ms, whatever the damping;
    - explicit: the integrator's own steps, the dissipation evaluated like
      every other force; ``substeps=None`` picks the fewest for which the
      fastest dissipation mode (rate
      :meth:`~finite_time_ctrl.Robot.dissipation_rate`) stays within the
      integrator's stability interval with a margin, ``h * rate <= 0.72 *
      bound`` (2 for RK4): 373 substeps per 1 ms period on xarm7.

    The modes: ``"explicit"`` always explicit; ``"implicit"`` exponential on
    any robot with damping or friction; ``"auto"`` (the default with RK4)
    exponential where ``h * rate > AUTO_EXPONENTIAL`` = 0.25, explicit below
    it, where explicit RK4 is accurate to 8e-6 per step on the fastest mode
    and cheaper. A robot with neither damping nor friction takes explicit
    RK4 steps in every mode, the same numbers; so does ``"auto"`` on a
    mildly damped robot (panda, baxter at 1 ms).
    :meth:`steps_exponentially` says which a period takes.

    Args:
        robot: The simulated robot.
        substeps: Integrator steps per control period, an integer >= 1, or
            ``None`` for the automatic count above.
        integrator: ``"rk4"``, ``"midpoint"``, ``"euler"`` or an
            :class:`~finite_time_ctrl.integrators.Integrator`.
        dissipation: ``"auto"``, ``"implicit"``, ``"explicit"``, or
            ``None``: ``"auto"`` with RK4, ``"explicit"`` with any other
            integrator (the exponential method is RK4's). Read back as the
            attribute ``dissipation``.

    Raises:
        TypeError: If ``robot`` is not a Robot.
        SettingError: If ``substeps`` is not an integer in
            [1, MAX_SUBSTEPS], the integrator is unknown, or
            ``dissipation`` is not a mode (or not ``"explicit"`` with an
            integrator other than RK4).
    """

    #: Name of ``ftc track --plant``.
    cli_name = "pinocchio"

    def __init__(
        self,
        robot: Robot,
        substeps: int | None = None,
        *,
        integrator="rk4",
        dissipation=None,
    ):
        """Check the settings (see the class docstring)."""
        if not isinstance(robot, Robot):
            raise TypeError(
                f"PinocchioPlant simulates a finite_time_ctrl.Robot; got "
                f"{type(robot).__name__} (use finite_time_ctrl.load_robot)"
            )
        if substeps is not None:
            substeps = check_substeps(substeps)
        self.robot = robot
        self.integrator = integrators.get(integrator)
        self.dissipation = _check_dissipation(dissipation, self.integrator)
        self._substeps = substeps
        self._move = np.add if robot.is_euclidean else robot.integrate

    @property
    def nq(self) -> int:
        """Size of the configuration."""
        return self.robot.nq

    @property
    def nv(self) -> int:
        """Size of the velocity."""
        return self.robot.nv

    def steps_exponentially(self, dt: float) -> bool:
        """Whether :meth:`step` takes exponential RK4 steps at period ``dt``.

        Never in the ``"explicit"`` mode or on a robot with neither damping
        nor friction; always otherwise in the ``"implicit"`` mode; in the
        ``"auto"`` mode where the step ``h`` has ``h * rate`` above
        ``AUTO_EXPONENTIAL`` = 0.25 (rate:
        :meth:`~finite_time_ctrl.Robot.dissipation_rate`).

        Args:
            dt: The control period [s].
        """
        return self._exponential(dt / self.substeps(dt))

    def step_name(self, dt: float) -> str:
        """Return the name of the step a period ``dt`` takes.

        ``"exponential_rk4"`` where it steps exponentially
        (:meth:`steps_exponentially`), else the integrator's name.

        Args:
            dt: The control period [s].
        """
        if self.steps_exponentially(dt):
            return EXPONENTIAL_RK4
        return self.integrator.name

    def _exponential(self, h: float) -> bool:
        """Whether steps of ``h`` [s] are exponential, by the mode's rule."""
        if self.dissipation == "explicit" or not self.robot.has_dissipation:
            return False
        if self.dissipation == "implicit":
            return True
        return self.robot.dissipation_rate() * h > AUTO_EXPONENTIAL

    def substeps(self, dt: float) -> int:
        """Return the integrator steps per control period ``dt`` [s].

        Raises:
            SettingError: If the automatic count exceeds MAX_SUBSTEPS.
        """
        if self._substeps is not None:
            return self._substeps
        if self._exponential(dt):
            # The factor forgives the round-off of dt = k * EXPONENTIAL_STEP.
            n = max(1, math.ceil(dt / EXPONENTIAL_STEP * (1.0 - 1e-12)))
            if n > MAX_SUBSTEPS:
                raise SettingError(
                    f"dt={dt:g} s would need {n} exponential steps of at "
                    f"most {EXPONENTIAL_STEP:g} s, more than "
                    f"MAX_SUBSTEPS={MAX_SUBSTEPS}; lower dt or give substeps"
                )
            return n
        rate = self.robot.dissipation_rate()
        bound = _STABILITY_MARGIN * self.integrator.real_stability_bound
        n = max(1, math.ceil(rate * dt / bound))
        if n > MAX_SUBSTEPS:
            raise SettingError(
                f"the damping and friction of {self.robot.name!r} relax "
                f"velocities at "
                f"{rate:.3g} 1/s: dt={dt:g} s would need {n} "
                f"substeps, more than MAX_SUBSTEPS={MAX_SUBSTEPS}; lower "
                f"dt, or check the URDF's <dynamics damping> and friction "
                f"(a larger Robot.coulomb_velocity makes friction softer)"
            )
        return n

    def step(self, q, v, tau, dt):
        """Return (q, v) one period ``dt`` later, shapes (N, nq), (N, nv).

        A joint without an actuator (:attr:`Robot.actuated`) gets no
        torque.
        """
        tau = self._applied(tau)
        n = self.substeps(dt)
        h = dt / n
        accel, move, method = (
            self._accel,
            self._move,
            self._method(dt),
        )
        for _ in range(n):
            q, v = method(accel, move, q, v, tau, h)
        return q, v

    def _applied(self, tau):
        """Return the torque the actuators apply: none on unactuated joints."""
        if self.robot.fully_actuated:
            return tau
        return np.where(self.robot.actuated, tau, 0.0)

    def _accel(self, q, v, tau):
        """Accelerations of a batch; NaN rows where M(q) is singular."""
        return self.robot.forward_dynamics(q, v, tau, on_singular="nan")

    def _method(self, dt):
        """Return ``step(accel, move, q, v, tau, h)`` for the period dt."""
        if not self.steps_exponentially(dt):
            return self.integrator.step
        robot = self.robot

        def step(accel, move, q, v, tau, h):
            return exponential_rk4_step(robot, accel, move, q, v, tau, h)

        return step

    def diagnose(self, q, v, tau, dt):
        """Say why a member's step failed, or None if it just diverged.

        Repeats the step of one member (rows (1, ·)) and reports a mass
        matrix that stopped being positive definite at a finite state.
        """
        found = []
        robot = self.robot
        tau = self._applied(tau)

        def accel(Q, V, T):
            A = robot.forward_dynamics(Q, V, T, on_singular="nan")
            finite = np.isfinite(Q).all() and np.isfinite(V).all()
            if finite and np.isfinite(T).all() and np.isnan(A).any():
                found.append(True)
            return A

        n = self.substeps(dt)
        method = self._method(dt)
        exponential = self.steps_exponentially(dt)
        for _ in range(n):
            finite = np.isfinite(q).all() and np.isfinite(v).all()
            if exponential and finite:
                # The step's linearisation factors M(q) (Cholesky).
                rates = linearisation(robot, q, v).rates
                found.extend([True] if np.isnan(rates).any() else [])
            if found:
                return (
                    "the plant's mass matrix stopped being positive definite"
                )
            q, v = method(accel, self._move, q, v, tau, dt / n)
            if found:
                return (
                    "the plant's mass matrix stopped being positive definite"
                )
        return None

    def describe(self, dt: float) -> dict:
        """Return what the plant is at period ``dt`` (a rollout's provenance).

        Args:
            dt: The control period [s].
        """
        return {
            "class": "finite_time_ctrl.plants.PinocchioPlant",
            "robot": self.robot.name,
            "integrator": self.integrator.name,
            "substeps": self.substeps(dt),
            "dissipation": {
                "mode": self.dissipation,
                "exponential": self.steps_exponentially(dt),
            },
        }

    def __repr__(self) -> str:
        """Show the robot, substeps, integrator and dissipation mode."""
        return (
            f"PinocchioPlant({self.robot!r}, substeps={self._substeps}, "
            f"integrator={self.integrator.name!r}, "
            f"dissipation={self.dissipation!r})"
        )


def check_substeps(substeps) -> int:
    """Return a count of integrator steps per period, checked.

    Raises:
        SettingError: If it is not an integer in [1, MAX_SUBSTEPS].
    """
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


#: The ways the plant integrates damping and friction.
DISSIPATION_MODES = ("auto", "implicit", "explicit")


def _check_dissipation(mode, integrator) -> str:
    """Return the dissipation mode, ``None`` resolved for the integrator."""
    exponential = isinstance(integrator, integrators.RK4)
    if mode is None:
        return "auto" if exponential else "explicit"
    if mode not in DISSIPATION_MODES:
        raise SettingError(
            f"dissipation must be one of "
            f"{', '.join(map(repr, DISSIPATION_MODES))} or None; got "
            f"dissipation={mode!r}"
        )
    if mode != "explicit" and not exponential:
        raise SettingError(
            f"dissipation={mode!r} steps by exponential RK4 and needs "
            f"integrator='rk4'; got integrator={integrator.name!r} (use "
            f"dissipation='explicit' with it)"
        )
    return mode
