"""Additive Gaussian measurement noise, on the configuration manifold."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._checks import non_negative_per_joint, seed_value
from .base import Measurement, Sensor

#: Most random numbers drawn at once [float64s]: draws are made for many
#: instants at a time (:data:`~finite_time_ctrl._loop.CHUNK` at most), but
#: never more than this, so a large batch does not hold gigabytes of them.
DRAW_BUDGET = 1 << 20
#: Most instants drawn at once (the loop's chunk of reference samples).
DRAW_INSTANTS = 4096


class NoiseState(NamedTuple):
    """The state of a :class:`Noise` stage for N rollouts.

    ``generator`` is the PCG64 state after every draw made so far;
    ``ahead`` (K, N, 2 nv) holds the standard normals drawn for the next K
    instants (K may be 0): per instant and member, nv for the positions,
    then nv for the velocities.
    """

    generator: dict
    ahead: np.ndarray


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

    The standard normals are drawn many instants at a time
    (:meth:`draws`), in the order of instants, then positions before
    velocities, then members, then joints: the stream is the same however
    it is cut, so the NumPy loop (which draws when it runs out) and the
    compiled engine (which is given each chunk's draws) see the same
    numbers.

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
    #: Its C++ twin in the engine (src/engine/sensors.cpp).
    engine_name = "noise"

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
        """Return the generator's state at the start, nothing drawn yet."""
        ahead = np.empty((0, n, 2 * self.robot.nv))
        return NoiseState(np.random.PCG64(self.seed).state, ahead)

    def draws(self, state, count):
        """Return the standard normals of the next ``count`` instants.

        Args:
            state: A :class:`NoiseState` of N rollouts.
            count: Instants, an integer >= 1.

        Returns:
            ``(z, state)``: z (count, N, 2 nv), per instant and member the
            nv position draws then the nv velocity draws, and the state
            after them.
        """
        generator, ahead = state
        if len(ahead) < count:
            _, n, width = ahead.shape
            per_instant = max(1, n * width)
            wanted = max(
                count - len(ahead),
                min(DRAW_INSTANTS, DRAW_BUDGET // per_instant),
            )
            bit = np.random.PCG64()
            bit.state = generator
            z = np.random.Generator(bit).standard_normal(
                (wanted, 2, n, width // 2)
            )
            new = z.transpose(0, 2, 1, 3).reshape(wanted, n, width)
            ahead = np.concatenate([ahead, new]) if len(ahead) else new
            generator = bit.state
        return ahead[:count], NoiseState(generator, ahead[count:])

    def measure(self, q, v, state, *, t, dt):
        """Return the noisy measurement; advance the generator."""
        z, state = self.draws(state, 1)
        nv = self.robot.nv
        dq = self.q_noise * z[0, :, :nv]
        dv = self.v_noise * z[0, :, nv:]
        q_m = self.robot.integrate(q, dq)
        return Measurement(q_m, None if v is None else v + dv), state
