"""The reference each registered law is exercised on in the generic tests.

The paper's trajectory starts with the elbow straight, where a planar
arm's tip Jacobian is singular: a task-space law refuses it there
(:class:`~finite_time_ctrl.exceptions.SingularityError`), as it should.
Such a law runs the same tests on a reference about a bent elbow.
"""

from __future__ import annotations

from finite_time_ctrl.controllers import TaskSpaceFIDC
from finite_time_ctrl.trajectories import PaperTrajectory, Sinusoid


def reference_for(law):
    """Return the paper's trajectory, or a regular one for a task law."""
    if isinstance(law, TaskSpaceFIDC):
        # Elbow at 1.2 +- 0.3 rad: the tip Jacobian stays far from rank 1.
        return Sinusoid(law.robot, 0.3, 0.5, center=[0.3, 1.2])
    return PaperTrajectory()
