"""A robot's model perturbed: the plant of a model-mismatch study.

The controllers of [SuZheng2011]_ assume the model is exact; the paper's
Section 5 does too. A mismatch study gives the plant a robot that differs
from the controller's: heavier or lighter links, an unknown payload held
at a frame, more or less damping and friction than identified.
:func:`perturbed` builds that robot from the nominal one, leaving the
nominal untouched.
"""

from __future__ import annotations

import math
import numbers

import pinocchio as pin

from .exceptions import SettingError
from .robot import Robot

#: Radius of the solid sphere a payload is modelled as, unless given [m].
PAYLOAD_RADIUS = 0.05


def perturbed(
    robot: Robot,
    *,
    mass_scale=1.0,
    payload=None,
    damping_scale: float = 1.0,
    friction_scale: float = 1.0,
    name: str | None = None,
) -> Robot:
    """Return a copy of ``robot`` with its dynamic parameters changed.

    Args:
        robot: The nominal robot (not modified).
        mass_scale: A factor > 0 on every link's mass and rotational
            inertia (about the link's centre of mass, which stays where it
            is), or ``{joint_name: factor}`` for the links those joints
            move (Pinocchio's body of each joint).
        payload: ``(mass, frame)`` or ``(mass, frame, radius)``: a solid
            sphere of ``mass`` [kg] >= 0 and ``radius`` [m] (default
            :data:`PAYLOAD_RADIUS`) centred on the origin of the named
            frame (a link, joint or any frame of the model), added to the
            body of the joint that moves that frame.
        damping_scale: A factor >= 0 on the viscous damping.
        friction_scale: A factor >= 0 on the Coulomb friction.
        name: The new robot's name; one describing the change if omitted.

    Raises:
        SettingError: If a factor or the payload's mass or radius is out
            of range, or a joint or frame name is not in the model (the
            message lists the names there are).
    """
    model = pin.Model(robot.model)
    for joint, factor in _scales(model, mass_scale).items():
        body = model.inertias[joint]
        model.inertias[joint] = pin.Inertia(
            factor * body.mass, body.lever, factor * body.inertia
        )
    if payload is not None:
        joint, inertia = _payload(model, payload)
        model.inertias[joint] = model.inertias[joint] + inertia
    damping_scale = _factor(damping_scale, "damping_scale", strict=False)
    friction_scale = _factor(friction_scale, "friction_scale", strict=False)
    return Robot(
        model,
        name=name or f"{robot.name} (perturbed)",
        urdf_path=robot.urdf_path,
        package_dirs=robot.package_dirs,
        damping=damping_scale * robot.damping,
        coulomb_friction=friction_scale * robot.coulomb_friction,
    )


def _factor(x, what, strict=True) -> float:
    ok = isinstance(x, numbers.Real) and not isinstance(x, bool)
    x = float(x) if ok else math.nan
    if not (math.isfinite(x) and (x > 0 if strict else x >= 0)):
        bound = "> 0" if strict else ">= 0"
        raise SettingError(
            f"{what} must be a finite number {bound}; got {x!r}"
        )
    return x


def _scales(model, mass_scale) -> dict:
    """Return {joint index: factor} of the bodies to scale."""
    if isinstance(mass_scale, dict):
        out = {}
        for joint, factor in mass_scale.items():
            if not model.existJointName(joint):
                names = ", ".join(list(model.names)[1:])
                raise SettingError(
                    f"mass_scale names joint {joint!r}, which the model does "
                    f"not have; its joints: {names}"
                )
            out[model.getJointId(joint)] = _factor(
                factor, f"mass_scale[{joint!r}]"
            )
        return out
    factor = _factor(mass_scale, "mass_scale")
    return (
        {} if factor == 1.0 else dict.fromkeys(range(1, model.njoints), factor)
    )


def _payload(model, payload):
    """Return the joint a payload rides on and its inertia in that joint."""
    if not isinstance(payload, (tuple, list)) or len(payload) not in (2, 3):
        raise SettingError(
            f"payload must be (mass, frame) or (mass, frame, radius); got "
            f"{payload!r}"
        )
    mass, frame = payload[0], payload[1]
    radius = payload[2] if len(payload) == 3 else PAYLOAD_RADIUS
    mass = _factor(mass, "the payload's mass [kg]", strict=False)
    radius = _factor(radius, "the payload's radius [m]", strict=False)
    if not (isinstance(frame, str) and model.existFrame(frame)):
        names = ", ".join(f.name for f in model.frames)
        raise SettingError(
            f"payload frame {frame!r} is not in the model; its frames: {names}"
        )
    f = model.frames[model.getFrameId(frame)]
    sphere = pin.Inertia.FromSphere(mass, radius)
    return f.parentJoint, f.placement.act(sphere)


__all__ = ["PAYLOAD_RADIUS", "perturbed"]
