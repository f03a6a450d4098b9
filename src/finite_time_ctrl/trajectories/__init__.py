"""Desired trajectories with analytic derivatives."""

from .base import Reference, Trajectory
from .paper import PaperTrajectory

__all__ = ["PaperTrajectory", "Reference", "Trajectory"]
