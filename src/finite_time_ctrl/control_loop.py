r"""One robot's whole pipeline, stepped once per period in your own loop.

:func:`~finite_time_ctrl.simulate` runs the sampled-data loop against a
simulated plant. On a robot the loop is yours: at each control instant
your driver reads the encoders, :meth:`ControlLoop.step` turns the
reading into the torque to send, and the loop holds every stage's state
(the reference, the sensors, the estimator, the law's integral or
history, the actuators, the final saturation) between calls::

    loop = ControlLoop(FIDC(robot, Kp=50, Kd=25, a1=0.5), traj, dt=1e-3)
    while running:
        q, v = driver.read()
        driver.send(loop.step(t, q, v))

Each call is one period of the loop ``simulate`` runs: the same
:meth:`~finite_time_ctrl.Pipeline.control` on NumPy, or the member twins
a rollout runs on the compiled engine (``src/engine/loop.cpp``), which
allocate nothing per call. The instant of a call is
:math:`k = \operatorname{round}(t / T)` at :math:`t_k = k T`: every stage
and the reference see :math:`t_k`, as in ``simulate``, so a loop that
jitters by less than half a period runs the same discrete-time system.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ._checks import positive_number, real_array
from ._compiled_loop import Describer, why_not_stages
from ._simulation_inputs import sampled
from .actuators import Saturation
from .controllers import FIDC
from .engine import core, dynamics, mode
from .exceptions import SettingError, ShapeError
from .pipeline import Pipeline, as_pipeline
from .robot import Robot
from .trajectories.base import Reference, Trajectory

__all__ = ["ControlLoop"]

#: Periods of the reference sampled at once (and of random draws taken).
#: The call that samples them pays the trajectory's evaluation in NumPy,
#: about 50 us plus 0.15-0.3 us a period, and the checks around it: 0.2
#: ms measured on the Panda for 256 (4096 would take 1-3 ms, more than a
#: 1 kHz period), under 1 us a call on average. simulate samples 4096 at
#: once; the samples are the same, each instant evaluated on its own.
REFERENCE_ROWS = 256
#: The engine's refusals a step is fed past (src/engine/loop.hpp).
_NO_REFERENCE, _NO_DRAWS = 7, 8


class ControlLoop:
    r"""A robot's pipeline and its state, stepped one control period a call.

    Args:
        controller: The law (a :class:`~finite_time_ctrl.Controller`, such
            as :class:`~finite_time_ctrl.FIDC` of Eq. (7) of
            [SuZheng2011]_), a whole :class:`~finite_time_ctrl.Pipeline`,
            or a :class:`~finite_time_ctrl.Robot`, which gets FIDC with its
            default gains (``FIDC.default_gains``: the paper's).
        trajectory: The reference, a
            :class:`~finite_time_ctrl.trajectories.Trajectory` on the
            law's robot, on the clock of ``t``.
        dt: The control period :math:`T` [s], > 0.
        sensor: Sensor stages for a law (see
            :class:`~finite_time_ctrl.Pipeline`); None: exact.
        estimator: An estimator for a law; None: the law's own or the
            measurement itself.
        actuator: Actuator stages for a law; None: the torque as computed.
        saturate: True (default): a final
            :class:`~finite_time_ctrl.actuators.Saturation` to the law's
            robot's URDF effort limits, as ``simulate(...,
            saturate=True)``, unless a Pipeline has its own; a Saturation
            stage: that one, replacing a Pipeline's; False: no other (a
            Pipeline's own stays).
        engine: ``"auto"`` steps on the compiled engine where it has a twin
            of every stage, ``"cpp"`` requires it, ``"numpy"`` (or
            ``FTC_ENGINE=numpy``) forces NumPy. :attr:`engine` says which
            runs, :attr:`engine_reason` why NumPy does.

    Attributes:
        pipeline: The :class:`~finite_time_ctrl.Pipeline` stepped.
        trajectory: The reference.
        dt: The control period [s].
        engine: ``"cpp"`` or ``"numpy"``.
        engine_reason: Why the engine does not run it, or None.

    Raises:
        TypeError: If ``controller``, ``trajectory`` or ``saturate`` is not
            of its kind.
        ShapeError: If the trajectory's sizes are not the robot's.
        SettingError: If ``dt`` is not > 0, a stage cannot run at ``dt``,
            the stages do not fit together, stages are given beside a
            Pipeline, or ``engine="cpp"`` and the engine cannot run it.
    """

    def __init__(
        self,
        controller,
        trajectory,
        *,
        dt,
        sensor=None,
        estimator=None,
        actuator=None,
        saturate=True,
        engine="auto",
    ):
        """Build the pipeline and its state (see the class docstring)."""
        if isinstance(controller, Robot):
            controller = FIDC(controller, **FIDC.default_gains)
        pipeline = as_pipeline(
            controller, sensor=sensor, estimator=estimator, actuator=actuator
        )
        pipeline = _saturated(pipeline, saturate)
        robot = pipeline.robot
        if not isinstance(trajectory, Trajectory):
            raise TypeError(
                f"trajectory must be a finite_time_ctrl Trajectory; got "
                f"{type(trajectory).__name__}"
            )
        if (trajectory.nq, trajectory.nv) != (robot.nq, robot.nv):
            raise ShapeError(
                f"the trajectory has nq={trajectory.nq}, nv={trajectory.nv} "
                f"but the law's robot has nq={robot.nq}, nv={robot.nv}"
            )
        self.dt = positive_number(dt, "dt", "s", "the control period")
        pipeline.check_period(self.dt)
        self.pipeline, self.trajectory = pipeline, trajectory
        #: Whether step() may be given v=None: the sensors make the
        #: velocity the estimator needs (or it needs none).
        self._without_v = (
            not pipeline.estimator.needs_velocity
            or pipeline.sensor.gives_velocity(False)
        )
        self.engine, self.engine_reason = _choose(pipeline, engine)
        nq, nv = robot.nq, robot.nv
        self._tau = np.zeros(nv)
        self._sat = None if pipeline.saturation is None else np.zeros(nv, bool)
        # The reference of instants k0 <= k < k0 + rows.
        self._ref: tuple = ()
        self._k0, self._rows = 0, 0
        self._core = None
        self._feeds: list = []
        if self.engine == "cpp":
            describe = Describer(nv, self.dt)
            sensors = describe.sensors(pipeline.sensor, 1)
            member = describe.member(pipeline, None, sensors, 0)
            self._feeds = describe.feeds
            self._core = core().Loop(dynamics(robot), member, self.dt)
        self._shape = (nq, nv)
        self.reset()

    @property
    def robot(self) -> Robot:
        """The law's (nominal) robot."""
        return self.pipeline.robot

    @property
    def last_reference(self) -> Reference | None:
        """The reference of the last instant (copies), or None before any."""
        k = self._last()
        if k is None:
            return None
        row = k - self._k0
        return Reference(*(x[row].copy() for x in self._ref))

    @property
    def last_saturated(self) -> np.ndarray | None:
        """Which torques of the last instant the final saturation clipped.

        A bool array (nv,) (a copy), or None without a saturation stage.
        """
        return None if self._sat is None else self._sat.copy()

    @property
    def last_time(self) -> float | None:
        """The last instant :math:`t_k = k T` stepped [s], or None."""
        k = self._last()
        return None if k is None else k * self.dt

    @property
    def missed(self) -> int:
        """Instants skipped so far: calls more than one period after the last.

        The stages step once per call, whatever the gap.
        """
        return self._missed if self._core is None else self._core.missed

    def reset(self) -> None:
        """Return every stage to its initial state; the next t is free."""
        self._state = self.pipeline.init_state(1)
        self._k, self._missed = None, 0
        for feed in self._feeds:
            feed[1] = feed[0].init_state(1)
        if self._core is not None:
            self._core.reset()
        self._tau[:] = 0.0

    def step(self, t, q, v=None) -> np.ndarray:
        r"""Return the torque of the instant ``t`` at the measured state.

        The sensors measure ``(q, v)``, the estimator estimates, the law
        computes the torque at the reference of :math:`t_k` and advances
        its state, the actuators and the final saturation pass it on.

        Args:
            t: The time of the instant [s], on the trajectory's clock; the
                instant is :math:`k = \operatorname{round}(t / T)` (halves
                to even), which must come after the last call's.
            q: Measured configuration, shape (nq,) [rad, m].
            v: Measured velocity, shape (nv,) [rad/s, m/s], or None where
                the sensors make the velocity themselves (encoders and
                :class:`~finite_time_ctrl.sensors.VelocityFromPositions`,
                or an observer).

        Returns:
            The torque to send, shape (nv,) [N m]: one array the loop
            owns and overwrites at the next call (copy it to keep it).
            Float64 vectors of the robot's sizes are read where they are;
            anything else is converted, or refused by name.

        Raises:
            SettingError: If ``t`` is not finite or does not come after the
                last instant, ``q`` or ``v`` is not finite, or ``v`` is None
                while the pipeline needs the plant's velocity.
            ShapeError: If ``q`` or ``v`` has the wrong shape.
        """
        if self._core is None:
            self._numpy_step(t, q, v)
            return self._tau
        try:
            refused = (v is None and not self._without_v) or self._core.step(
                t, q, v, self._tau, self._sat
            )
        except TypeError:  # t is not a float: said by the checked path
            refused = True
        if refused:
            self._engine_slow_step(t, q, v)
        return self._tau

    def _numpy_step(self, t, q, v):
        """One instant through :meth:`Pipeline.control`, as _loop runs it."""
        k = self._instant(t)
        q, v = self._checked(q, v)
        if not 0 <= k - self._k0 < self._rows:
            self._sample(k)
        row = k - self._k0
        q_d, v_d, a_d = (x[row : row + 1] for x in self._ref)
        tau, sat, self._state = self.pipeline.control(
            q, v, q_d, v_d, a_d, self._state, t=k * self.dt, dt=self.dt
        )
        self._tau[:] = tau[0]
        if self._sat is not None:
            self._sat[:] = sat[0]
        if self._k is not None:
            self._missed += k - self._k - 1
        self._k = k

    def _engine_slow_step(self, t, q, v):
        """A step the engine refused: name the culprit, or feed it, again.

        The engine refuses without changing anything when an input is not
        a finite float64 vector of the robot's size, ``t`` is not after the
        last instant, or the reference or the draws run out; this checks
        and converts the inputs, samples the reference, takes the draws
        and steps again.
        """
        self._instant(t)
        q, v = self._checked(q, v)
        q = np.ascontiguousarray(q[0])
        v = None if v is None else np.ascontiguousarray(v[0])
        for _ in range(3):  # at most: a reference, draws, done
            code = self._core.step(t, q, v, self._tau, self._sat)
            if code == 0:
                return
            if code == _NO_REFERENCE:
                self._sample(self._core.instant(t))
            elif code == _NO_DRAWS:
                self._draw()
            else:  # pragma: no cover - checked above
                raise RuntimeError(
                    f"the engine refused checked inputs: {code}"
                )
        raise RuntimeError("the engine refused a fed step")  # pragma: no cover

    def _last(self) -> int | None:
        """The last instant stepped, or None."""
        if self._core is None:
            return self._k
        return self._core.last if self._core.started else None

    def _instant(self, t) -> int:
        """Return the instant k of ``t``, checking it comes after the last."""
        if isinstance(t, bool) or not isinstance(t, numbers.Real):
            raise SettingError(
                f"t must be a real number of seconds; got {type(t).__name__}"
            )
        if not math.isfinite(t):
            raise SettingError(f"t must be finite [s]; got t={t!r}")
        k = round(t / self.dt)
        last = self._last()
        if last is not None and k <= last:
            raise SettingError(
                f"t={t!r} s is the instant t_k={k * self.dt!r} s, not after "
                f"the last call's t_k={last * self.dt!r} s: t must advance "
                f"by at least one period dt={self.dt!r} s (call reset() to "
                f"start again)"
            )
        return k

    def _sample(self, k):
        """Sample the reference of instants k <= j < k + REFERENCE_ROWS."""
        nq, nv = self._shape
        t = np.arange(k, k + REFERENCE_ROWS) * self.dt
        self._ref = tuple(
            np.ascontiguousarray(x, float)
            for x in sampled(self.trajectory, t, nq, nv)
        )
        self._k0, self._rows = k, REFERENCE_ROWS
        if self._core is not None:
            self._core.set_reference(*self._ref, k)

    def _draw(self):
        """Take the random draws of the next REFERENCE_ROWS calls (engine)."""
        for f, feed in enumerate(self._feeds):
            z, feed[1] = feed[0].draws(feed[1], REFERENCE_ROWS)
            self._core.bind(f, np.ascontiguousarray(z[:, 0, :]))

    def _checked(self, q, v):
        """Return ``q``, ``v`` as (1, ·) float arrays, or name the culprit."""
        nq, nv = self._shape
        q = _vector(q, "q", nq, "nq")
        if v is None:
            if not self._without_v:
                raise SettingError(
                    f"v=None, but the pipeline's sensors "
                    f"({type(self.pipeline.sensor).__name__}) do not make "
                    f"the velocity its estimator "
                    f"{type(self.pipeline.estimator).__name__} needs: pass "
                    f"the measured v, or add sensors.PositionsOnly and "
                    f"sensors.VelocityFromPositions stages"
                )
            return q[None], None
        return q[None], _vector(v, "v", nv, "nv")[None]

    def __repr__(self) -> str:
        """Show the pipeline, the period and the engine."""
        return (
            f"ControlLoop({self.pipeline!r}, {self.trajectory!r}, "
            f"dt={self.dt!r}, engine={self.engine!r})"
        )


def _saturated(pipeline: Pipeline, saturate) -> Pipeline:
    """Return the pipeline with the final saturation ``saturate`` asks."""
    if isinstance(saturate, Saturation):
        return pipeline.with_saturation(saturate)
    if saturate is True:
        if pipeline.saturation is not None:  # the Pipeline's own stays
            return pipeline
        return pipeline.with_saturation(Saturation(pipeline.robot))
    if saturate is False:
        return pipeline
    raise TypeError(
        f"saturate must be True, False or a Saturation stage; got "
        f"{type(saturate).__name__}"
    )


def _choose(pipeline: Pipeline, engine) -> tuple[str, str | None]:
    """Return ``(engine, reason)``: which path steps, and why not the C++."""
    if mode(engine) == "numpy":
        return "numpy", "NumPy was asked for (engine='numpy' or FTC_ENGINE)"
    reason = why_not_stages([pipeline])
    if reason is None:
        return "cpp", None
    if engine == "cpp":
        raise SettingError(
            f"engine='cpp' cannot run this loop: {reason}; use "
            f"engine='auto' to fall back to NumPy"
        )
    return "numpy", reason


def _vector(x, name, size, size_name) -> np.ndarray:
    """Return a finite float vector of ``size``, or name what is wrong."""
    x = real_array(x, name)
    if x.shape != (size,):
        raise ShapeError(
            f"{name} has shape {x.shape} but the robot has {size_name}="
            f"{size}; pass one measurement ({size},)"
        )
    if not np.all(np.isfinite(x)):
        bad = int(np.flatnonzero(~np.isfinite(x))[0])
        raise SettingError(
            f"{name} must be finite; {name}[{bad}] = {float(x[bad])!r}"
        )
    return x
