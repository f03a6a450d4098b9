"""Imperfect sensing around any controller: noise, encoders, velocity."""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import SettingError
from ._wrapper import ControllerWrapper, check_period, period

_WHERE = "NoisySensors"


class NoisySensors(ControllerWrapper):
    r"""The wrapped law sees measured, not true, joint states.

    At each control instant, in this order (each optional):

    1. **Encoder quantization**: :math:`q_m = s\,\mathrm{round}(q / s)`
       with :math:`s = 2\pi / \text{counts}` [rad].
    2. **Additive noise**: :math:`q_m \mathrel{+}= \sigma_q n_q`,
       :math:`v_m = v + \sigma_v n_v`, :math:`n \sim N(0, 1)` i.i.d.
    3. **Velocity from positions**: if ``velocity_cutoff`` is given the
       measured velocity is the finite difference of measured positions
       through a first-order low-pass filter of cutoff :math:`f_c` [Hz],
       :math:`v_{m,k} = \alpha v_{m,k-1} + (1 - \alpha)(q_{m,k} -
       q_{m,k-1}) / T`, :math:`\alpha = e^{-2\pi f_c T}` (``inf``: the raw
       difference); the true velocity is not read. At k = 0 the filter
       starts from the true velocity.

    The noise samples of step k are drawn at step k - 1 from a generator
    carried in the state (seeded by ``seed``): rollouts are reproducible,
    and batch members draw independent streams. Beyond [SuZheng2011]_,
    which assumes exact measurements.

    Args:
        inner: The wrapped controller.
        dt: The control period T the loop runs at [s].
        q_noise: Standard deviation of position noise [rad], >= 0.
        v_noise: Standard deviation of velocity noise [rad/s], >= 0
            (ignored when the velocity comes from positions).
        counts: Encoder counts per revolution (an integer >= 1), or None.
        velocity_cutoff: Cutoff of the velocity filter [Hz], > 0, or
            None to read the (noisy) velocity.
        seed: Seed of the noise generator.

    Raises:
        SettingError: If a setting is outside its range (named).
    """

    def __init__(
        self,
        inner,
        *,
        dt,
        q_noise=0.0,
        v_noise=0.0,
        counts=None,
        velocity_cutoff=None,
        seed=0,
    ):
        """Check the settings (see the class docstring)."""
        super().__init__(inner)
        self.dt = period(dt, _WHERE)
        self.q_noise = _non_negative(q_noise, "q_noise")
        self.v_noise = _non_negative(v_noise, "v_noise")
        if counts is not None:
            if isinstance(counts, bool) or int(counts) != counts or counts < 1:
                raise SettingError(
                    f"{_WHERE}: counts must be an integer >= 1 (per "
                    f"revolution) or None; got counts={counts!r}"
                )
            counts = int(counts)
        self.counts = counts
        if velocity_cutoff is not None:
            velocity_cutoff = float(velocity_cutoff)
            if not velocity_cutoff > 0:
                raise SettingError(
                    f"{_WHERE}: velocity_cutoff must be > 0 [Hz] or None; "
                    f"got velocity_cutoff={velocity_cutoff!r}"
                )
        self.velocity_cutoff = velocity_cutoff
        self.seed = int(seed)

    def _settings(self):
        return {
            "dt": self.dt,
            "q_noise": self.q_noise,
            "v_noise": self.v_noise,
            "counts": self.counts,
            "velocity_cutoff": self.velocity_cutoff,
            "seed": self.seed,
        }

    # The state: (inner state, generator state, noise (nq, nv) of this
    # step, previous measured q, previous measured v).
    def init_state(self, n):
        """Return the state of ``n`` rollouts at their start."""
        rng = np.random.Generator(np.random.PCG64(self.seed))
        noise = self._draw(rng, n)
        return (
            self.inner.init_state(n),
            rng.bit_generator.state,
            noise,
            None,
            None,
        )

    def _draw(self, rng, n):
        r = self.robot
        return (
            self.q_noise * rng.standard_normal((n, r.nq)),
            self.v_noise * rng.standard_normal((n, r.nv)),
        )

    def measure(self, q, v, state):
        """Return the measured ``(q_m, v_m)`` at this step, (N, ·)."""
        _, _, (nq, nv), q_prev, v_prev = state
        q_m = q
        if self.counts is not None:
            s = 2.0 * math.pi / self.counts
            q_m = s * np.round(q_m / s)
        q_m = q_m + nq
        if self.velocity_cutoff is None:
            return q_m, v + nv
        if q_prev is None:
            return q_m, v
        raw = self.robot.difference(q_prev, q_m) / self.dt
        alpha = math.exp(-2.0 * math.pi * self.velocity_cutoff * self.dt)
        return q_m, alpha * v_prev + (1.0 - alpha) * raw

    def torques(self, q, v, q_d, v_d, a_d, state=None):
        """Return the wrapped law's torques at the measured state."""
        if state is None:
            state = self.init_state(q.shape[0])
        q_m, v_m = self.measure(q, v, state)
        return self.inner.torques(q_m, v_m, q_d, v_d, a_d, state[0])

    def update_state(self, state, dt, q, v, q_d, v_d, a_d):
        """Advance the wrapped law on measurements; draw the next noise."""
        check_period(dt, self.dt, _WHERE)
        inner, rng_state, _, _, _ = state
        q_m, v_m = self.measure(q, v, state)
        if inner is not None:
            inner = self.inner.update_state(inner, dt, q_m, v_m, q_d, v_d, a_d)
        bit = np.random.PCG64()
        bit.state = rng_state
        rng = np.random.Generator(bit)
        noise = self._draw(rng, q.shape[0])
        return (inner, bit.state, noise, q_m, v_m)


def _non_negative(value, name) -> float:
    value = float(value)
    if not (math.isfinite(value) and value >= 0):
        raise SettingError(
            f"{_WHERE}: {name} must be finite and >= 0; got {name}={value!r}"
        )
    return value
