"""Additive Gaussian measurement noise, on the configuration manifold."""

from __future__ import annotations

import numpy as np

from .._checks import non_negative_per_joint, seed_value
from .base import Measurement, Sensor


class Noise(Sensor):
    r"""White Gaussian noise on measured positions and velocities.

    .. math:: q_m = q \oplus \sigma_q n_q, \qquad
              \dot q_m = \dot q + \sigma_v n_v, \qquad n \sim N(0, I)

    i.i.d. per joint and instant; :math:`\oplus` moves along the tangent
    vector (:meth:`~finite_time_ctrl.Robot.integrate`), so a continuous
    joint's angle is what is disturbed, not its (cos, sin). Both draws are
    made at every instant (velocity noise included where no velocity is
    measured), from a generator carried in the state and seeded by
    ``seed``: a rollout is reproducible, and batch members draw
    independent streams.

    Args:
        robot: The robot.
        q_noise: :math:`\sigma_q` [rad or m], >= 0, a number or one per
            joint.
        v_noise: :math:`\sigma_v` [rad/s or m/s], >= 0.
        seed: Seed of the generator, an integer >= 0.

    Raises:
        SettingError: If a setting is out of range.
    """

    cli_name = "noise"
    parameter_names = ("q_noise", "v_noise", "seed")

    def __init__(self, robot, q_noise=0.0, v_noise=0.0, *, seed=0):
        """Check the settings (see the class docstring)."""
        super().__init__(robot)
        nv = robot.nv
        self.q_noise = non_negative_per_joint(
            q_noise, nv, "q_noise", "Noise", "[rad]"
        )
        self.v_noise = non_negative_per_joint(
            v_noise, nv, "v_noise", "Noise", "[rad/s]"
        )
        self.seed = seed_value(seed, "Noise")

    def init_state(self, n):
        """Return the generator's state at the start."""
        return np.random.PCG64(self.seed).state

    def measure(self, q, v, state, *, t, dt):
        """Return the noisy measurement; advance the generator."""
        bit = np.random.PCG64()
        bit.state = state
        rng = np.random.Generator(bit)
        n, nv = q.shape[0], self.robot.nv
        dq = self.q_noise * rng.standard_normal((n, nv))
        dv = self.v_noise * rng.standard_normal((n, nv))
        q_m = self.robot.integrate(q, dq)
        return Measurement(q_m, None if v is None else v + dv), bit.state
