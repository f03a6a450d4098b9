r"""The controller side of the loop: sensor, estimator, law, actuator.

At each control instant :math:`t_k` a :class:`Pipeline` turns the plant's
state and the reference into the torque the plant receives::

    (q, v) -> sensor -> y -> estimator -> x_hat -> law -> u -> actuator -> tau
                                 ^                      |
                                 +---- u of t_(k-1) ----+

each stage with its own explicit state, all carried in one
:class:`PipelineState`, all given the time and the period by the loop.
The loop (:func:`~finite_time_ctrl.simulate`) runs one pipeline per batch
member; the plant and its disturbances are the other side of the loop.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from .actuators import Actuator, ActuatorChain, Saturation
from .controllers.base import Controller
from .disturbances import Disturbance, DisturbanceSum
from .estimators import Estimate, Estimator, IdentityEstimator
from .exceptions import SettingError, ShapeError
from .sensors import ExactSensor, Measurement, Sensor, SensorChain
from .stage import Immutable


class PipelineState(NamedTuple):
    """The state of every stage of a pipeline, for N rollouts."""

    sensor: Any
    estimator: Any
    law: Any
    actuator: Any
    #: The law's torque of the last instant (N, nv), None at the start:
    #: what the estimator is told was commanded over the past period.
    command: np.ndarray | None


class Pipeline(Immutable):
    """Sensor, estimator, law and actuator stages, run in that order.

    Args:
        law: The control law (a :class:`~finite_time_ctrl.Controller`).
        sensor: A :class:`~finite_time_ctrl.sensors.Sensor`, a sequence of
            them (a :class:`~finite_time_ctrl.sensors.SensorChain`), or
            None: :class:`~finite_time_ctrl.sensors.ExactSensor`.
        estimator: An :class:`~finite_time_ctrl.estimators.Estimator`, or
            None: the law's own
            (:meth:`~finite_time_ctrl.Controller.default_estimator`) if it
            has one, else
            :class:`~finite_time_ctrl.estimators.IdentityEstimator`.
        actuator: An :class:`~finite_time_ctrl.actuators.Actuator`, a
            sequence of them, or None (the torque passes as computed). A
            :class:`~finite_time_ctrl.actuators.Saturation` at the end is
            the pipeline's :attr:`saturation`, whose clipping the loop
            records (``Rollout.saturated``).

    Raises:
        TypeError: If a stage is not of its kind.
        ShapeError: If a stage's robot does not have the law's sizes.
        SettingError: If the estimator needs velocities the sensors do not
            give, or estimates a disturbance the law does not compensate.
    """

    def __init__(self, law, *, sensor=None, estimator=None, actuator=None):
        """Check that the stages fit together (see the class docstring)."""
        if not isinstance(law, Controller):
            raise TypeError(
                f"law must be a finite_time_ctrl Controller; got "
                f"{type(law).__name__}"
            )
        robot = law.robot
        self.law = law
        self.sensor = _one(sensor, Sensor, SensorChain, "sensor") or (
            ExactSensor(robot)
        )
        self.estimator = (
            _one(estimator, Estimator, None, "estimator")
            or law.default_estimator()
            or IdentityEstimator(robot)
        )
        stages = _flat_actuators(actuator)
        saturation = None
        if stages and isinstance(stages[-1], Saturation):
            saturation = stages.pop()
        self.actuator = (
            None
            if not stages
            else stages[0]
            if len(stages) == 1
            else ActuatorChain(stages)
        )
        self.saturation = saturation
        for stage in self.stages():
            sizes = (stage.robot.nq, stage.robot.nv)
            if sizes != (robot.nq, robot.nv):
                raise ShapeError(
                    f"the {stage.stage_kind} {type(stage).__name__} is built "
                    f"on a robot with nq={sizes[0]}, nv={sizes[1]} but the "
                    f"law's has nq={robot.nq}, nv={robot.nv}"
                )
        if self.estimator.needs_velocity and not self.sensor.gives_velocity(
            True
        ):
            raise SettingError(
                f"the sensors ({type(self.sensor).__name__}) give positions "
                f"only but the estimator {type(self.estimator).__name__} "
                f"needs velocities: add a sensors.VelocityFromPositions "
                f"stage, or choose an estimator that estimates the velocity"
            )
        if self.estimator.estimates_disturbance and not (
            law.compensates_disturbance
        ):
            raise SettingError(
                f"the estimator {type(self.estimator).__name__} estimates a "
                f"disturbance but the law {type(law).__name__} does not "
                f"compensate one"
            )

    @property
    def robot(self):
        """The law's (nominal) robot."""
        return self.law.robot

    def stages(self) -> list:
        """Return the stages in the order they run."""
        out = [self.sensor, self.estimator, self.law]
        if self.actuator is not None:
            out.append(self.actuator)
        if self.saturation is not None:
            out.append(self.saturation)
        return out

    def with_saturation(self, saturation: Saturation) -> Pipeline:
        """Return the pipeline with ``saturation`` as its last stage.

        An existing final saturation is replaced.
        """
        actuators = [] if self.actuator is None else [self.actuator]
        return Pipeline(
            self.law,
            sensor=self.sensor,
            estimator=self.estimator,
            actuator=[*actuators, saturation],
        )

    def check_period(self, dt: float) -> None:
        """Refuse a period a stage cannot run at.

        Raises:
            SettingError: Naming the stage.
        """
        for stage in self.stages():
            stage.check_period(dt)

    def init_state(self, n: int) -> PipelineState:
        """Return the state of ``n`` rollouts at their start."""
        return PipelineState(
            self.sensor.init_state(n),
            self.estimator.init_state(n),
            self.law.init_state(n),
            None if self.actuator is None else self.actuator.init_state(n),
            None,
        )

    def control(self, q, v, q_d, v_d, a_d, state, *, t, dt):
        """Return the torque of one control instant for a batch.

        Args:
            q: The plant's configurations, shape (N, nq).
            v: The plant's velocities, shape (N, nv).
            q_d: Desired configurations, shape (N, nq).
            v_d: Desired velocities, shape (N, nv).
            a_d: Desired accelerations, shape (N, nv).
            state: The :class:`PipelineState` of this instant.
            t: The time of the instant [s].
            dt: The control period [s].

        Returns:
            ``(tau, saturated, state)``: the torques the plant receives
            (N, nv) [N m], which entries the final saturation clipped (a
            bool array, or None without one), and the state of the next
            instant.
        """
        s_sensor, s_est, s_law, s_act, command = state
        if self.sensor.is_identity:
            y = Measurement(q, v)
        else:
            y, s_sensor = self.sensor.measure(q, v, s_sensor, t=t, dt=dt)
        if self.estimator.is_identity:
            x = Estimate(y.q, y.v)
        else:
            x, s_est = self.estimator.estimate(y, command, s_est, t=t, dt=dt)
        law = self.law
        u = law.batch_torques(
            x.q, x.v, q_d, v_d, a_d, s_law, t=t, dt=dt, w=x.w
        )
        if s_law is not None:
            s_law = law.update_state(
                s_law, x.q, x.v, q_d, v_d, a_d, t=t, dt=dt
            )
        tau = u
        if self.actuator is not None:
            tau, s_act = self.actuator.apply(tau, s_act, t=t, dt=dt)
        saturated = None
        if self.saturation is not None:
            saturated = self.saturation.clipped(tau)
            tau, _ = self.saturation.apply(tau, None, t=t, dt=dt)
        return tau, saturated, PipelineState(s_sensor, s_est, s_law, s_act, u)

    def describe(self) -> dict:
        """Return every stage, as JSON-ready data (the loop's provenance)."""
        return {
            "sensor": self.sensor.describe(),
            "estimator": self.estimator.describe(),
            "law": self.law.describe(),
            "actuator": None
            if self.actuator is None
            else self.actuator.describe(),
            "saturation": None
            if self.saturation is None
            else self.saturation.describe(),
        }

    def __repr__(self) -> str:
        """Show the stages that are not the defaults."""
        parts = [repr(self.law)]
        if not self.sensor.is_identity:
            parts.append(f"sensor={self.sensor!r}")
        if not self.estimator.is_identity:
            parts.append(f"estimator={self.estimator!r}")
        if self.actuator is not None:
            parts.append(f"actuator={self.actuator!r}")
        if self.saturation is not None:
            parts.append(f"saturation={self.saturation!r}")
        return f"Pipeline({', '.join(parts)})"


def as_pipeline(controller, **stages) -> Pipeline:
    """Return ``controller`` as a Pipeline: a law gets the given stages.

    Args:
        controller: A :class:`Pipeline` or a law.
        **stages: ``sensor``, ``estimator``, ``actuator`` for a law; with a
            Pipeline they must be None.

    Raises:
        TypeError: If ``controller`` is neither.
        SettingError: If stages are given with a Pipeline.
    """
    if isinstance(controller, Pipeline):
        given = sorted(k for k, v in stages.items() if v is not None)
        if given:
            raise SettingError(
                f"{', '.join(given)} given beside a Pipeline, which has its "
                f"own stages; build the Pipeline with them"
            )
        return controller
    if not isinstance(controller, Controller):
        raise TypeError(
            f"controller must be a finite_time_ctrl Controller or Pipeline; "
            f"got {type(controller).__name__}"
        )
    return Pipeline(controller, **stages)


def as_disturbance(disturbance):
    """Return one disturbance stage (or None) from a stage or a sequence.

    Raises:
        TypeError: If an item is not a Disturbance.
    """
    return _one(disturbance, Disturbance, DisturbanceSum, "disturbance")


def _one(value, kind, chain, name):
    """Return a stage of ``kind`` from a stage, a sequence, or None."""
    if value is None or isinstance(value, kind):
        return value
    if (
        chain is not None
        and isinstance(value, Sequence)
        and not isinstance(value, str)
    ):
        items = list(value)
        if not items:
            return None
        for item in items:
            if not isinstance(item, kind):
                raise TypeError(
                    f"a {name} stage must be a finite_time_ctrl "
                    f"{kind.__name__}; got {type(item).__name__}"
                )
        return items[0] if len(items) == 1 else chain(items)
    raise TypeError(
        f"{name} must be a finite_time_ctrl {kind.__name__}"
        f"{' or a sequence of them' if chain else ''}; got "
        f"{type(value).__name__}"
    )


def _flat_actuators(value) -> list:
    """Return the actuator stages of ``value`` in order, chains opened."""
    stage = _one(value, Actuator, ActuatorChain, "actuator")
    if stage is None:
        return []
    if isinstance(stage, ActuatorChain):
        return [s for part in stage.stages for s in _flat_actuators(part)]
    return [stage]


__all__ = ["Pipeline", "PipelineState", "as_disturbance", "as_pipeline"]
