"""A plant with a constant disturbance torque on its joints."""

from __future__ import annotations

import numpy as np

from ..exceptions import SettingError


class DisturbedPlant:
    r"""Another plant, with a constant torque added to the applied one.

    :math:`M\ddot q + C\dot q + D\dot q + g = \tau + d`: the loop, the
    controller and ``Rollout.tau`` (the controller's torque) are
    unchanged; only the plant feels ``d``. Beyond [SuZheng2011]_, whose
    model is exact. Wraps any :class:`~finite_time_ctrl.plants.Plant`
    (model mismatch is a plant built on another robot).

    Args:
        plant: The wrapped plant (a PinocchioPlant, a MuJoCoPlant...).
        torque: The disturbance d per velocity, shape (nv,) [N m].

    Raises:
        SettingError: If ``torque`` is not finite or has the wrong shape.
    """

    def __init__(self, plant, torque):
        """Check the disturbance (see the class docstring)."""
        d = np.array(torque, dtype=float)
        if d.shape != (plant.nv,) or not np.all(np.isfinite(d)):
            raise SettingError(
                f"DisturbedPlant: torque must be finite with shape "
                f"({plant.nv},); got torque={torque!r}"
            )
        d.flags.writeable = False
        self.plant = plant
        self.torque = d
        if hasattr(plant, "robot"):
            self.robot = plant.robot
        if hasattr(plant, "diagnose"):
            self.diagnose = lambda q, v, tau, dt: plant.diagnose(
                q, v, tau + d, dt
            )

    @property
    def nq(self) -> int:
        """Size of the configuration."""
        return self.plant.nq

    @property
    def nv(self) -> int:
        """Size of the velocity."""
        return self.plant.nv

    def step(self, q, v, tau, dt):
        """Return the wrapped plant's step under ``tau + d``."""
        return self.plant.step(q, v, tau + self.torque, dt)

    def __repr__(self) -> str:
        """Show the wrapped plant and the disturbance."""
        return f"DisturbedPlant({self.plant!r}, torque={self.torque.tolist()})"
