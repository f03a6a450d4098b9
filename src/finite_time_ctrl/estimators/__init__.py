"""Estimator stages: the state the law acts on, from the measurements.

The loop's estimator is :class:`IdentityEstimator` (the measurement itself)
unless another is given, or the law brings its own
(:meth:`~finite_time_ctrl.Controller.default_estimator`).
:class:`HomogeneousObserver` estimates positions, velocities and a lumped
disturbance from measured positions alone. An estimator of another
package registers through the entry-point group
``finite_time_ctrl.estimators`` (:mod:`finite_time_ctrl.registry`).
"""

from .base import Estimate, Estimator
from .homogeneous_observer import HomogeneousObserver
from .identity import IdentityEstimator

__all__ = ["Estimate", "Estimator", "HomogeneousObserver", "IdentityEstimator"]
