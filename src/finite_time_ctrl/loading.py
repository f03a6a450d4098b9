"""``load_robot``: a :class:`~finite_time_ctrl.Robot` from a name or a file."""

from __future__ import annotations

import difflib
from pathlib import Path

import pinocchio as pin

from ._resources import bundled_robots
from .exceptions import ModelError, RobotNotFoundError
from .robot import Robot


def load_robot(name_or_path, *, package_dirs=()) -> Robot:
    """Load a fixed-base robot.

    Args:
        name_or_path: The name of a bundled robot (``"paper_2dof"``), the
            path of a URDF file, a ``pin.Model`` or a ``pin.RobotWrapper``.
        package_dirs: Extra directories searched for ``package://`` URIs.

    Returns:
        The robot, with mimic joints resolved (``mimic=True``).

    Raises:
        RobotNotFoundError: If the name is unknown or the file is missing.
        ModelError: If the URDF cannot be parsed.
    """
    if isinstance(name_or_path, pin.RobotWrapper):
        return Robot(name_or_path.model)
    if isinstance(name_or_path, pin.Model):
        return Robot(name_or_path)
    bundled = bundled_robots()
    key = str(name_or_path)
    if key in bundled:
        return _from_urdf(bundled[key], key, package_dirs)
    path = Path(key).expanduser()
    if path.suffix.lower() == ".urdf" or path.exists():
        if not path.is_file():
            raise RobotNotFoundError(f"URDF file not found: {path}")
        return _from_urdf(path, path.stem, package_dirs)
    close = difflib.get_close_matches(key, list(bundled), n=5, cutoff=0.5)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    raise RobotNotFoundError(
        f"unknown robot {key!r}: not a known name and not a file"
        f"{hint} Known names: {', '.join(bundled)}"
    )


def _from_urdf(path: Path, name: str, package_dirs) -> Robot:
    try:
        model = pin.buildModelFromUrdf(str(path), mimic=True)
    except (RuntimeError, ValueError) as err:
        raise ModelError(f"cannot parse URDF {path}: {err}") from err
    return Robot(model, name=name, urdf_path=path, package_dirs=package_dirs)
