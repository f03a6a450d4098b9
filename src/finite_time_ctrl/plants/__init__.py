"""Plants: what the loop simulates, behind one protocol.

:class:`Plant` states what the loop needs; :class:`PinocchioPlant` is the
default (a :class:`~finite_time_ctrl.Robot` wrapped by ``simulate``);
:class:`MuJoCoPlant` simulates the same model with MuJoCo (optional); a
class of your own with ``nq``, ``nv`` and ``step`` fits the same slot, and
one of another package is offered by name through the entry-point group
``finite_time_ctrl.plants`` (:mod:`finite_time_ctrl.registry`).
Disturbances acting in the plant are stages of their own
(:mod:`finite_time_ctrl.disturbances`).
"""

from .. import registry as _registry
from .base import Plant
from .mujoco_plant import MuJoCoPlant
from .pinocchio_plant import MAX_SUBSTEPS, PinocchioPlant

for _cls in (PinocchioPlant, MuJoCoPlant):
    _registry.of("plant").add(_cls.cli_name, _cls)

__all__ = [
    "MAX_SUBSTEPS",
    "MuJoCoPlant",
    "Plant",
    "PinocchioPlant",
]
