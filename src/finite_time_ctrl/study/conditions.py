"""The real-condition options of a study: noise, delay, disturbance.

Noise, delay and disturbance are wrappers of a controller or a plant
(:mod:`finite_time_ctrl.controllers.sensing`,
:mod:`~finite_time_ctrl.controllers.delayed`,
:mod:`~finite_time_ctrl.plants.disturbed`). A study sweeps one through a
:class:`Condition`: the factor ``condition.<name>`` gives each member a
value, and the condition turns that value into the wrapped controller
and/or plant of the member. Those of :data:`BUILT_IN` are built in; a
study may add its own under other names.
"""

from __future__ import annotations

import functools
import numbers
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..exceptions import SettingError


@dataclass(frozen=True)
class Condition:
    """How a factor value becomes a wrapped controller and/or plant.

    Both callables must be picklable (module-level functions or
    ``functools.partial`` of them), since they travel to the workers with
    the study, and importable there.

    Args:
        controller: ``controller(value, controller) -> Controller``, e.g.
            a measurement-noise wrapper of standard deviation ``value``;
            ``None`` leaves the controller alone.
        plant: ``plant(value, plant) -> Plant``, e.g. a torque
            disturbance of amplitude ``value``; ``None`` leaves the plant
            alone. Members with different values then run in different
            batches (they do not share a plant).
        context: If True the callables are also given the keywords ``dt``
            (the study's period [s]) and ``seed`` (an integer drawn from
            the study's seed, the member's point and its Monte-Carlo seed:
            the same for every controller of one point and seed).
    """

    controller: Callable | None = None
    plant: Callable | None = None
    context: bool = False


def member_seed(study_seed: int, point: int, seed: int) -> int:
    """Return the noise seed of a member: one per (point, Monte-Carlo seed)."""
    sequence = np.random.SeedSequence([study_seed, point, seed, 11])
    return int(sequence.generate_state(1)[0])


def with_position_noise(value, controller, *, dt, seed):
    """Gaussian noise of standard deviation ``value`` [rad] on measured q."""
    from ..controllers.sensing import NoisySensors

    if value == 0:
        return controller
    return NoisySensors(controller, dt=dt, q_noise=value, seed=seed)


def with_velocity_noise(value, controller, *, dt, seed):
    """Gaussian noise of standard deviation ``value`` [rad/s] on measured v."""
    from ..controllers.sensing import NoisySensors

    if value == 0:
        return controller
    return NoisySensors(controller, dt=dt, v_noise=value, seed=seed)


def with_delay(value, controller, *, dt, seed):
    """The torque applied ``value`` periods late (an integer >= 0)."""
    from ..controllers.delayed import TorqueDelay

    periods = _whole(value, "delay", of=" of periods")
    if periods == 0:
        return controller
    return TorqueDelay(controller, periods=periods)


def with_quantization(value, controller, *, dt, seed):
    """Encoders of ``value`` counts per revolution (0: exact positions)."""
    from ..controllers.sensing import NoisySensors

    if value == 0:
        return controller
    counts = _whole(value, "quantization")
    return NoisySensors(controller, dt=dt, counts=counts)


def with_measurement_delay(value, controller, *, dt, seed):
    """The law sees the state ``value`` periods old (an integer >= 0)."""
    from ..controllers.measurement_delay import MeasurementDelay

    periods = _whole(value, "measurement_delay", of=" of periods")
    if periods == 0:
        return controller
    return MeasurementDelay(controller, periods=periods)


def with_torque_disturbance(value, controller, *, dt, seed, **options):
    """A time-varying torque of amplitude ``value`` [N m] on the joints.

    Args:
        value: The amplitude A of
            :class:`~finite_time_ctrl.controllers.TorqueDisturbance`.
        controller: The wrapped controller.
        dt: The control period [s].
        seed: The member's seed (the draws of a random disturbance).
        **options: ``kind`` and the other settings of
            :class:`~finite_time_ctrl.controllers.TorqueDisturbance`.
    """
    from ..controllers.disturbance import TorqueDisturbance

    if value == 0:
        return controller
    return TorqueDisturbance(
        controller, dt=dt, amplitude=value, seed=seed, **options
    )


def _whole(value, name, of="") -> int:
    if not (
        isinstance(value, numbers.Real)
        and float(value).is_integer()
        and value >= 0
    ):
        raise SettingError(
            f"condition.{name} is a whole number{of} >= 0; got {value!r}"
        )
    return int(value)


def with_disturbance(value, plant, *, dt, seed):
    """A constant torque ``value`` [N m] on every joint of the plant."""
    from ..plants.disturbed import DisturbedPlant

    if value == 0:
        return plant
    return DisturbedPlant(plant, np.full(plant.nv, float(value)))


#: The conditions every study knows, by the name of their factor.
BUILT_IN = {
    "noise": Condition(controller=with_position_noise, context=True),
    "velocity_noise": Condition(controller=with_velocity_noise, context=True),
    "delay": Condition(controller=with_delay, context=True),
    "disturbance": Condition(plant=with_disturbance, context=True),
    "quantization": Condition(controller=with_quantization, context=True),
    "measurement_delay": Condition(
        controller=with_measurement_delay, context=True
    ),
    **{
        f"disturbance_{kind}": Condition(
            controller=functools.partial(with_torque_disturbance, kind=kind),
            context=True,
        )
        for kind in ("sine", "impulse", "random")
    },
}
