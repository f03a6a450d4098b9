"""Estimator stages: the state the law acts on, from the measurements.

The loop's estimator is :class:`IdentityEstimator` (the measurement itself)
unless another is given. An estimator of another package registers
through the entry-point group ``finite_time_ctrl.estimators``
(:mod:`finite_time_ctrl.registry`).
"""

from .base import Estimate, Estimator
from .identity import IdentityEstimator

__all__ = ["Estimate", "Estimator", "IdentityEstimator"]
