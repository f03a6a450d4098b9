"""Design by the theory: gains for a settling time and an effort budget.

* :func:`settling_time`: each joint's settling time under Eq. (9) of
  [SuZheng2011]_, computed exactly (not by the sampled loop);
* :func:`fidc_gains_for`: per-joint FIDC gains for a settling time, from
  one scalar solve and the homogeneity's gain-scaling law;
* :func:`fastest_within_effort`: the largest uniform speed-up whose
  rollout keeps every joint within a fraction of its effort limit;
* :func:`predicted_floor`, :func:`largest_period`: the sampled loop's
  floor at another period, and the largest period for an accuracy;
* :func:`output_feedback_gains_for`: output-feedback FIDC's law and
  observer for a settling time, the sensors and the model's uncertainty.

See docs/design.md.
"""

from .effort import EffortResult, fastest_within_effort, predicted_torques
from .fidc_gains import DAMPING, FIDCDesign, fidc_gains_for, initial_errors
from .floor import (
    floor_exponent,
    largest_period,
    measured_floor,
    predicted_floor,
)
from .output_feedback import (
    OutputFeedbackDesign,
    noise_spread,
    output_feedback_gains_for,
    sensor_sigma,
)
from .settling import error_trajectory, settling_time

__all__ = [
    "DAMPING",
    "EffortResult",
    "FIDCDesign",
    "error_trajectory",
    "fastest_within_effort",
    "fidc_gains_for",
    "floor_exponent",
    "initial_errors",
    "largest_period",
    "measured_floor",
    "noise_spread",
    "OutputFeedbackDesign",
    "output_feedback_gains_for",
    "predicted_floor",
    "predicted_torques",
    "sensor_sigma",
    "settling_time",
]
