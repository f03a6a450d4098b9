"""Encoders: quantized, noisy, offset positions, and no velocity."""

from __future__ import annotations

import numpy as np

from .chain import SensorChain
from .noise import Noise
from .offset import Offset
from .positions_only import PositionsOnly
from .quantization import Quantization


class Encoders(SensorChain):
    r"""What a robot without tachometers gives its controller.

    .. math:: q_m = \mathrm{Q}(q \oplus \delta) \oplus \sigma n

    the joint angles with a calibration offset :math:`\delta`, rounded to
    the encoder's counts (:class:`~finite_time_ctrl.sensors.Quantization`),
    with additive noise (:class:`~finite_time_ctrl.sensors.Noise`); no
    velocity (:class:`~finite_time_ctrl.sensors.PositionsOnly`). A chain
    of those stages, each optional.

    Args:
        robot: The robot.
        counts: Counts per revolution (an integer >= 1, or one per
            joint), or None: not quantized.
        noise: Standard deviation of the position noise [rad], >= 0.
        offset: Calibration offset per joint [rad] (a number or one per
            joint).
        seed: Seed of the noise, an integer >= 0.

    Raises:
        SettingError: If a setting is out of range.
    """

    cli_name = "encoders"
    parameter_names = ("counts", "noise", "offset", "seed")

    def __init__(self, robot, counts=None, *, noise=0.0, offset=0.0, seed=0):
        """Build the chain (see the class docstring)."""
        stages = []
        if np.any(np.asarray(offset, dtype=float) != 0):
            stages.append(Offset(robot, offset))
        if counts is not None:
            stages.append(Quantization(robot, counts))
        if np.any(np.asarray(noise, dtype=float) != 0):
            stages.append(Noise(robot, q_noise=noise, seed=seed))
        stages.append(PositionsOnly(robot))
        super().__init__(stages)
        self.counts = counts
        self.noise = noise
        self.offset = offset
        self.seed = seed
