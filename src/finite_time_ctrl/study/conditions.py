"""The real-condition options of a study: noise, delay, disturbance.

A study sweeps a real condition through a :class:`Condition`: the factor
``condition.<name>`` gives each member a value, and the condition turns
that value into a stage of the member's loop: a sensor
(:mod:`finite_time_ctrl.sensors`), an estimator, an actuator
(:mod:`finite_time_ctrl.actuators`) or a disturbance acting in the plant
(:mod:`finite_time_ctrl.disturbances`). A member's stages of one kind
apply in the order of the study's factors. Those of :data:`BUILT_IN` are
built in; a study may add its own under other names.
"""

from __future__ import annotations

import functools
import numbers
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..exceptions import SettingError

#: The stage kinds a condition may make.
KINDS = ("sensor", "estimator", "actuator", "disturbance")


@dataclass(frozen=True)
class Condition:
    """How a factor value becomes a stage of a member's loop.

    ``build`` must be picklable (a module-level function or a
    ``functools.partial`` of one), since it travels to the workers with
    the study, and importable there.

    Args:
        kind: The stage kind it makes, one of :data:`KINDS`.
        build: ``build(value, robot, *, seed) -> stage or None``: the stage
            for a factor value on the member's nominal robot (None: no
            stage at this value, e.g. zero noise). ``seed`` is an integer
            drawn from the study's seed, the member's point and its
            Monte-Carlo seed: the same for every controller of one point
            and seed (common random numbers).

    Raises:
        SettingError: If ``kind`` is not one of :data:`KINDS`.
    """

    kind: str
    build: Callable

    def __post_init__(self):
        """Check the kind."""
        if self.kind not in KINDS:
            raise SettingError(
                f"a Condition makes a stage of kind {', '.join(KINDS)}; got "
                f"kind={self.kind!r}"
            )


def member_seed(study_seed: int, point: int, seed: int) -> int:
    """Return the noise seed of a member: one per (point, Monte-Carlo seed)."""
    sequence = np.random.SeedSequence([study_seed, point, seed, 11])
    return int(sequence.generate_state(1)[0])


def position_noise(value, robot, *, seed):
    """Gaussian noise of standard deviation ``value`` [rad] on measured q."""
    from ..sensors import Noise

    return None if value == 0 else Noise(robot, q_noise=value, seed=seed)


def velocity_noise(value, robot, *, seed):
    """Gaussian noise of standard deviation ``value`` [rad/s] on measured v."""
    from ..sensors import Noise

    return None if value == 0 else Noise(robot, v_noise=value, seed=seed)


def quantization(value, robot, *, seed):
    """Encoders of ``value`` counts per revolution (0: exact positions)."""
    from ..sensors import Quantization

    counts = whole(value, "quantization")
    return None if counts == 0 else Quantization(robot, counts)


def velocity_from_positions(value, robot, *, seed):
    """No tachometer: the velocity is a filtered finite difference.

    The measured velocity is dropped and replaced by the backward
    difference of the measured positions through a first-order filter of
    cutoff ``value`` [Hz] (``inf``: unfiltered), what a drive without a
    tachometer computes; 0: the measured velocity is kept. A law with its
    own observer (:class:`~finite_time_ctrl.OutputFeedbackFIDC`) ignores
    it.
    """
    from ..sensors import PositionsOnly, SensorChain, VelocityFromPositions

    if isinstance(value, bool) or not (
        isinstance(value, numbers.Real) and value >= 0
    ):
        raise SettingError(
            f"condition.velocity_from_positions is a cutoff >= 0 [Hz] (0: "
            f"the measured velocity, inf: unfiltered); got {value!r}"
        )
    if value == 0:
        return None
    return SensorChain(
        [PositionsOnly(robot), VelocityFromPositions(robot, value)]
    )


def measurement_delay(value, robot, *, seed):
    """The law sees the state ``value`` periods old (an integer >= 0)."""
    from ..sensors import MeasurementDelay

    periods = whole(value, "measurement_delay", of=" of periods")
    return None if periods == 0 else MeasurementDelay(robot, periods)


def torque_delay(value, robot, *, seed):
    """The torque applied ``value`` periods late (an integer >= 0)."""
    from ..actuators import TorqueDelay

    periods = whole(value, "delay", of=" of periods")
    return None if periods == 0 else TorqueDelay(robot, periods)


def torque_disturbance(value, robot, *, seed, kind="constant", **options):
    """A torque of amplitude ``value`` [N m] on the joints, in the plant.

    Args:
        value: The amplitude A of
            :class:`~finite_time_ctrl.disturbances.TorqueDisturbance`.
        robot: The member's nominal robot (its joints).
        seed: The member's seed (the draws of a random disturbance).
        kind: The kind of disturbance (default ``"constant"``).
        **options: The other settings of
            :class:`~finite_time_ctrl.disturbances.TorqueDisturbance`.
    """
    from ..disturbances import TorqueDisturbance

    if value == 0:
        return None
    if kind == "random":
        options = {"seed": seed, **options}
    return TorqueDisturbance(robot, kind, value, **options)


def whole(value, name, of="") -> int:
    """Return a condition's whole number >= 0.

    Raises:
        SettingError: If it is not one.
    """
    if not (
        isinstance(value, numbers.Real)
        and not isinstance(value, bool)
        and float(value).is_integer()
        and value >= 0
    ):
        raise SettingError(
            f"condition.{name} is a whole number{of} >= 0; got {value!r}"
        )
    return int(value)


#: The conditions every study knows, by the name of their factor.
BUILT_IN = {
    "noise": Condition("sensor", position_noise),
    "velocity_noise": Condition("sensor", velocity_noise),
    "quantization": Condition("sensor", quantization),
    "velocity_from_positions": Condition("sensor", velocity_from_positions),
    "measurement_delay": Condition("sensor", measurement_delay),
    "delay": Condition("actuator", torque_delay),
    "disturbance": Condition("disturbance", torque_disturbance),
    **{
        f"disturbance_{kind}": Condition(
            "disturbance", functools.partial(torque_disturbance, kind=kind)
        )
        for kind in ("sine", "impulse", "random")
    },
}
