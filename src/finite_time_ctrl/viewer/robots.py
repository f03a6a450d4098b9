"""Find the robot a saved rollout was simulated on."""

from __future__ import annotations

import os
from pathlib import Path

from ..exceptions import RobotNotFoundError
from ..robot import Robot
from ..rollout import Rollout


def robot_for_rollout(
    rollout: Rollout,
    robot=None,
    *,
    package_dirs=(),
    strict: bool = True,
    locked_joints=None,
    actuation=None,
):
    """Return the :class:`Robot` to draw ``rollout`` with.

    A rollout file is not trusted to say where meshes may be read from:
    only ``package_dirs`` (the caller's) and, for a robot of the registry,
    the registry's own directories are searched. The rollout's recorded
    ``plant_package_dirs`` are ignored.

    Args:
        rollout: A rollout, typically read by :meth:`Rollout.load`.
        robot: A :class:`Robot`, a robot name or a URDF path; if omitted,
            the rollout's ``settings`` tell: the robot of the registry it
            was loaded by name from, else its URDF if that file exists.
        package_dirs: Directories for ``package://`` meshes.
        strict: ``load_robot``'s ``strict`` (False: a URDF failing a
            physics check loads with a warning).
        locked_joints: Joints to lock; if None, those the rollout's robot
            had locked (``settings["plant_load"]``), at the same values.
        actuation: ``load_robot``'s ``actuation``; if None, the rollout's
            robot's.

    Raises:
        RobotNotFoundError: If the robot cannot be found; pass ``robot``.
    """
    from ..loading import load_robot
    from ..robot_names import find_robot

    if isinstance(robot, Robot):
        return robot
    settings = rollout.settings
    recorded = settings.get("plant_load") or {}
    if not isinstance(recorded, dict):
        recorded = {}
    options = {
        "package_dirs": package_dirs,
        "strict": strict,
        "actuation": actuation or recorded.get("actuation"),
    }
    if locked_joints is not None:
        options["locked_joints"] = list(locked_joints)
    elif recorded.get("locked_joints"):
        options["locked_joints"] = list(recorded["locked_joints"])
        if recorded.get("q_locked") is not None:
            options["q_locked"] = recorded["q_locked"]
    if robot is not None:
        return load_robot(robot, **options)
    urdf = recorded.get("urdf") or settings.get("plant_urdf")
    name = (
        recorded.get("name")
        or settings.get("robot")
        or settings.get("plant")  # a rollout saved before 0.2
    )
    entry = None
    if isinstance(name, str) and name:
        try:
            entry = find_robot(name)
        except RobotNotFoundError:
            pass
    if entry is not None and (not urdf or _same(entry.urdf, urdf)):
        return load_robot(name, **options)
    if urdf and Path(urdf).is_file():
        return load_robot(urdf, **options)
    raise RobotNotFoundError(
        f"cannot tell which robot this rollout was simulated on (robot="
        f"{name!r}, plant_urdf={urdf!r}); pass it: --robot NAME_OR_URDF, "
        "or robot= in Python"
    )


def _same(a, b) -> bool:
    """Whether two paths name the same file."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False
