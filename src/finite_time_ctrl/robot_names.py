"""Robots loadable by name: the bundled URDFs and example-robot-data's arms.

example-robot-data 4.4 and later ship only data: URDFs and meshes under
``cmeel.prefix/share/example-robot-data/robots`` of the installed
distribution, found here through :mod:`importlib.metadata` (no Python
loader, and not the ``example-robot-data-loaders`` package, which pins an
older data release). Only fixed-base manipulators are listed: each entry
below has been checked to load, pass :mod:`~finite_time_ctrl.validation`
and track a trajectory with FIDC (``tests/unit/test_robot_names.py``).
"""

from __future__ import annotations

import difflib
import importlib.metadata
from dataclasses import dataclass
from pathlib import Path

from ._resources import bundled_robots
from .exceptions import RobotNotFoundError

_ERD = "example-robot-data"
_ERD_PREFIX = "cmeel.prefix/share/example-robot-data/robots"

#: Fixed-base arms of example-robot-data 6: name -> path under robots/.
ERD_ARMS = {
    "panda": "panda_description/urdf/panda.urdf",
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "ur3_limited": "ur_description/urdf/ur3_joint_limited_robot.urdf",
    "ur5_limited": "ur_description/urdf/ur5_joint_limited_robot.urdf",
    "ur10_limited": "ur_description/urdf/ur10_joint_limited_robot.urdf",
    "kinova": "kinova_description/robots/kinova.urdf",
    "xarm7": "xarm_description/urdf/xarm7.urdf",
    "z1": "z1_description/urdf/z1.urdf",
    "so100": "so_arm_description/urdf/so100.urdf",
    "so101": "so_arm_description/urdf/so101.urdf",
    "talos_arm": "talos_data/robots/talos_left_arm.urdf",
    "baxter": "baxter_description/urdf/baxter.urdf",
    "finger_edu": "finger_edu_description/robots/finger_edu.urdf",
    "asr_twodof": "asr_twodof_description/urdf/TwoDofs.urdf",
    "double_pendulum": "double_pendulum_description/urdf/double_pendulum.urdf",
    "double_pendulum_continuous": (
        "double_pendulum_description/urdf/double_pendulum_continuous.urdf"
    ),
    "double_pendulum_simple": (
        "double_pendulum_description/urdf/double_pendulum_simple.urdf"
    ),
}


#: Arms whose URDF's <transmission> elements leave out joints the real
#: robot drives: z1's omit its gripper (a motor on the real Z1), baxter's
#: list the grippers only (its arms and head pan have motors too).
ACTUATED_ANYWAY = {
    "z1": "its transmissions omit the gripper, which has a motor",
    "baxter": "its transmissions list the grippers only; the arms and "
    "the head pan have motors",
}


@dataclass(frozen=True)
class RobotEntry:
    """A robot known by name.

    Attributes:
        name: The name ``load_robot`` accepts.
        urdf: The URDF file.
        source: ``"bundled"`` or ``"example-robot-data <version>"``.
        package_dirs: Directories for its ``package://`` URIs.
        actuation: ``load_robot``'s default ``actuation`` for it:
            ``"all"`` where the file's ``<transmission>`` elements are
            known to leave actuated joints out (:data:`ACTUATED_ANYWAY`).
    """

    name: str
    urdf: Path
    source: str
    package_dirs: tuple[Path, ...] = ()
    actuation: str = "urdf"


def erd_robots_dir() -> Path | None:
    """Return example-robot-data's ``robots/`` directory, or None.

    None when the distribution is not installed or ships no data there
    (releases before 4.4 kept their files elsewhere).
    """
    try:
        dist = importlib.metadata.distribution(_ERD)
    except importlib.metadata.PackageNotFoundError:
        return None
    root = Path(dist.locate_file(_ERD_PREFIX))
    return root if root.is_dir() else None


def erd_version() -> str | None:
    """Return the installed example-robot-data version, or None."""
    try:
        return importlib.metadata.version(_ERD)
    except importlib.metadata.PackageNotFoundError:
        return None


def known_robots() -> dict[str, RobotEntry]:
    """Return every robot loadable by name, bundled ones first."""
    out = {
        name: RobotEntry(name, path, "bundled")
        for name, path in bundled_robots().items()
    }
    root = erd_robots_dir()
    if root is None:
        return out
    source = f"{_ERD} {erd_version()}"
    for name, rel in ERD_ARMS.items():
        urdf = root / rel
        if urdf.is_file():
            # Meshes are named package://example-robot-data/robots/...: the
            # package directory is share/, which holds example-robot-data/.
            out.setdefault(
                name,
                RobotEntry(
                    name,
                    urdf,
                    source,
                    (root.parent.parent,),
                    "all" if name in ACTUATED_ANYWAY else "urdf",
                ),
            )
    return out


def find_robot(name: str) -> RobotEntry:
    """Return the entry of a robot name.

    Raises:
        RobotNotFoundError: If the name is unknown; the message lists the
            close matches and every known name.
    """
    known = known_robots()
    if name in known:
        return known[name]
    close = difflib.get_close_matches(name, list(known), n=5, cutoff=0.5)
    hint = f"; did you mean {', '.join(close)}?" if close else "."
    extra = ""
    if erd_robots_dir() is None:
        extra = (
            " (example-robot-data is not installed: "
            "pip install 'example-robot-data>=4.4')"
        )
    raise RobotNotFoundError(
        f"unknown robot {name!r}: not a known name and not a file{hint} "
        f"Known names: {', '.join(known)}{extra}"
    )
