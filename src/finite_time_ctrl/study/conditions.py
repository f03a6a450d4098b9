"""The extension point for the real-condition options of the loop.

Noise, delay and disturbance are built as wrappers of a controller or a
plant (the wrappers themselves live with the loop, not here). A study
sweeps one through a :class:`Condition`: the factor
``condition.<name>`` gives each member a value, and the condition turns
that value into the wrapped controller and/or plant of the member.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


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
    """

    controller: Callable | None = None
    plant: Callable | None = None
