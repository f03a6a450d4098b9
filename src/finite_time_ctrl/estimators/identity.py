"""The default estimator: the measurement is the estimate."""

from __future__ import annotations

from .base import Estimate, Estimator


class IdentityEstimator(Estimator):
    """The law acts on the measured state itself (the paper's case).

    The default estimator of a loop; the loop skips it. It needs measured
    velocities.

    Args:
        robot: The robot.
    """

    cli_name = "identity"
    is_identity = True

    def estimate(self, y, tau, state, *, t, dt):
        """Return the measured ``(q, v)``."""
        return Estimate(y.q, y.v), state
