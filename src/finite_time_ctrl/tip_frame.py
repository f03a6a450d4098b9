"""The arm's tip: where an end effector, a payload and a trace sit."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .robot import MIMIC_JOINT, Robot


def tip_frame(robot: Robot) -> str:
    """Name the link at the end of the robot's kinematic chain.

    The deepest joint the controllers drive (the most joints between it
    and the world; mimic joints follow another and are passed over), then
    among the links that joint moves (Pinocchio's body frames, including
    links welded to it by fixed joints) the one farthest from the joint's
    origin; on a tie the later one, as URDFs declare a tool flange after
    the link it is fixed to. ``tool`` on the paper's arm (not the rotor,
    whose mimic joint is as deep as the elbow), ``panda_hand_tcp`` on the
    Panda with its fingers locked, ``tool0`` on a UR5.
    """
    model = robot.model
    driven = [
        j
        for j in range(1, model.njoints)
        if model.joints[j].shortname() != MIMIC_JOINT
    ]
    joint = max(driven, key=lambda j: len(model.supports[j]))
    best, best_d = None, -1.0
    for frame in model.frames:
        if frame.parentJoint != joint or frame.type != pin.FrameType.BODY:
            continue
        d = float(np.linalg.norm(frame.placement.translation))
        if d >= best_d - 1e-12:
            best, best_d = frame.name, max(d, best_d)
    return best


__all__ = ["tip_frame"]
