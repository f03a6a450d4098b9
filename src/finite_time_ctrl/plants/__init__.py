"""Plants: what the loop simulates, behind one protocol.

:class:`Plant` states what the loop needs; :class:`PinocchioPlant` is the
default (a :class:`~finite_time_ctrl.Robot` wrapped by ``simulate``);
:class:`MuJoCoPlant` simulates the same URDF with MuJoCo (optional); a
class of your own with ``nq``, ``nv`` and ``step`` fits the same slot.
"""

from .base import Plant
from .disturbed import DisturbedPlant
from .mujoco_plant import MuJoCoPlant
from .pinocchio_plant import MAX_SUBSTEPS, PinocchioPlant

__all__ = [
    "MAX_SUBSTEPS",
    "DisturbedPlant",
    "MuJoCoPlant",
    "Plant",
    "PinocchioPlant",
]
