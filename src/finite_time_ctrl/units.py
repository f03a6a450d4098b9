"""The unit of each velocity coordinate: radians or metres.

A revolute or continuous joint moves by radians under torques in N m; a
prismatic joint by metres under forces in N. Tables, figures and reports
that show per-joint figures take their units from here, so that a
gripper finger is not labelled "80.0 N m" and "settled to 0.001 rad".
"""

from __future__ import annotations

from typing import NamedTuple

from .robot import MIMIC_JOINT

#: The words that name a gripper's joints in the URDFs seen so far.
GRIPPER_WORDS = ("finger", "gripper")


class JointUnits(NamedTuple):
    """Units of one velocity coordinate.

    Attributes:
        position: ``"rad"`` or ``"m"``.
        velocity: ``"rad/s"`` or ``"m/s"``.
        effort: ``"N m"`` or ``"N"``.
    """

    position: str
    velocity: str
    effort: str


ROTARY = JointUnits("rad", "rad/s", "N m")
LINEAR = JointUnits("m", "m/s", "N")


def joint_units(robot) -> list[JointUnits]:
    """Return the units of each velocity of ``robot``, shape (nv,).

    Prismatic joints (Pinocchio's ``JointModelP*`` and the prismatic
    unaligned joint) are linear; every other joint is rotary.
    """
    model = robot.model
    out = [ROTARY] * robot.nv
    for i in range(1, model.njoints):
        joint = model.joints[i]
        if joint.nv and _prismatic(joint.shortname()):
            for k in range(joint.idx_v, joint.idx_v + joint.nv):
                out[k] = LINEAR
    return out


def _prismatic(shortname: str) -> bool:
    return shortname.startswith("JointModelP") and shortname != MIMIC_JOINT


def gripper_joints(robot) -> list[str]:
    """Return the joints of a gripper: their names say finger or gripper.

    Mimic joints are left out (locking the joint they follow locks them).
    """
    model = robot.model
    return [
        model.names[i]
        for i in range(1, model.njoints)
        if model.joints[i].nv
        and model.joints[i].shortname() != MIMIC_JOINT
        and any(w in model.names[i].lower() for w in GRIPPER_WORDS)
    ]


def per_unit(values, units, attr: str = "position") -> str:
    """Return ``"0.001 rad"`` or ``"0.001 rad or m"`` for a tolerance.

    Args:
        values: The value (one number).
        units: The robot's :func:`joint_units`.
        attr: Which unit: ``"position"``, ``"velocity"`` or ``"effort"``.
    """
    seen = []
    for u in units:
        name = getattr(u, attr)
        if name not in seen:
            seen.append(name)
    return f"{values:g} {' or '.join(seen)}"
