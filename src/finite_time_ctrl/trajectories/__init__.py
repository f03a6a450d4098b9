"""Desired trajectories with analytic derivatives."""

from .base import Reference, Trajectory
from .coverage import check_coverage
from .paper import PaperTrajectory
from .quintic import Quintic
from .sampled import SampledTrajectory
from .sinusoid import Sinusoid
from .spline import Spline

__all__ = [
    "PaperTrajectory",
    "Quintic",
    "Reference",
    "SampledTrajectory",
    "Sinusoid",
    "Spline",
    "Trajectory",
    "check_coverage",
]
