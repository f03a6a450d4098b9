"""Which joints of a URDF have an actuator: its ``<transmission>`` elements.

A URDF that has ``<transmission>`` elements and leaves a moving joint out
of them describes a joint without an actuator: it was ignored, and a file
that actuates only its elbow got torque on both joints. Such a joint now
gets no torque in the plants, and the model-based laws, which compute a
torque on every joint, refuse the robot until the joint is locked
(:class:`~finite_time_ctrl.Controller`). ``actuation="all"`` reads the
file as actuating every joint, for a file whose transmissions are known to
be incomplete.
"""

from __future__ import annotations

import warnings

from .exceptions import ModelWarning, SettingError
from .robot import MIMIC_JOINT
from .validation.unread import transmission_joints

#: Values of ``load_robot(actuation=)``.
ACTUATION = ("urdf", "all")


def unactuated_joints(path, root, model, actuation: str) -> tuple:
    """Return the moving joints of ``model`` the URDF gives no actuator.

    Mimic joints follow their primary joint and are never listed.

    Args:
        path: The URDF, as the user named it (for the warning).
        root: Its ``<robot>`` element.
        model: The Pinocchio model (after locking joints).
        actuation: ``"urdf"`` (the file's transmissions, if it has any)
            or ``"all"``.

    Warns:
        ModelWarning: If joints are left without an actuator: they get no
            torque in the plant, and how to change that.

    Raises:
        SettingError: If ``actuation`` is not one of :data:`ACTUATION`.
    """
    if actuation not in ACTUATION:
        raise SettingError(
            f"actuation must be one of {', '.join(map(repr, ACTUATION))}; "
            f"got actuation={actuation!r}"
        )
    actuated = transmission_joints(root)
    if actuation == "all" or actuated is None:
        return ()
    out = tuple(
        model.names[i]
        for i in range(1, model.njoints)
        if model.joints[i].nv > 0
        and model.joints[i].shortname() != MIMIC_JOINT
        and model.names[i] not in actuated
    )
    if out:
        names = ", ".join(repr(n) for n in out)
        warnings.warn(
            f"{path}: its <transmission> elements give joints {names} no "
            f"actuator: the plant applies no torque to them, and the "
            f"model-based laws refuse the robot; lock them (locked_joints=, "
            f"ftc: --lock), or, if the file's transmissions are incomplete, "
            f"load it with actuation='all' (ftc: --actuation all)",
            ModelWarning,
            stacklevel=3,
        )
    return out
