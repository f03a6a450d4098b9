"""The robots, references and initial states the benchmarks run.

The larger models come from example-robot-data (a dependency of the
package), loaded with ``pin.buildModelFromUrdf(path, mimic=True)`` and
wrapped in :class:`finite_time_ctrl.Robot` directly. Nothing is downloaded.
"""

from __future__ import annotations

import functools
import importlib.metadata
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

import finite_time_ctrl as ftc
from finite_time_ctrl.trajectories import PaperTrajectory

#: Benchmark robots, smallest first.
NAMES = ("paper_2dof", "ur5", "panda", "talos_left_arm", "talos_fixed")

_URDF = {
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "talos_left_arm": "talos_data/robots/talos_left_arm.urdf",
    # The whole humanoid on a fixed base: a 32-joint tree.
    "talos_fixed": "talos_data/robots/talos_reduced.urdf",
}
_PANDA_FINGERS = ("panda_finger_joint1", "panda_finger_joint2")


@dataclass
class Case:
    """A robot with a reference and an initial state for it."""

    name: str
    robot: ftc.Robot
    trajectory: PaperTrajectory
    q0: np.ndarray
    urdf: Path | None


def robots_dir() -> Path:
    """Return example-robot-data's ``robots`` directory."""
    dist = importlib.metadata.distribution("example-robot-data")
    root = Path(dist.locate_file("cmeel.prefix/share/example-robot-data"))
    return root / "robots"


@functools.lru_cache(maxsize=None)
def load(name: str) -> Case:
    """Return the benchmark case ``name`` (one of :data:`NAMES`)."""
    if name == "paper_2dof":
        robot = ftc.load_robot("paper_2dof")
        return Case(
            name,
            robot,
            PaperTrajectory(),
            np.array([2.0, -1.0]),
            robot.urdf_path,
        )
    if name not in _URDF:
        raise KeyError(f"unknown benchmark robot {name!r}; known: {NAMES}")
    path = robots_dir() / _URDF[name]
    model = pin.buildModelFromUrdf(str(path), mimic=True)
    if name == "panda":
        ids = [model.getJointId(j) for j in _PANDA_FINGERS]
        model = pin.buildReducedModel(model, ids, pin.neutral(model))
    # Coulomb friction off: the cases time the loop against the Pinocchio
    # calls of one RK4 substep, and the regularised friction of some URDFs
    # (Talos) would make the plant take dozens of substeps per period.
    robot = ftc.Robot(
        model, name=name, urdf_path=path, coulomb_friction=np.zeros(model.nv)
    )
    n = robot.nv
    # Eq. (16)'s shape on every joint, amplitudes a few tenths of a radian
    # about the middle of each joint's range (the neutral configuration
    # where a range is not finite), so no joint leaves its limits.
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    finite = np.isfinite(lo) & np.isfinite(hi) & (hi - lo < 1e3)
    offset = np.where(finite, 0.5 * (lo + hi), pin.neutral(model))
    traj = PaperTrajectory(
        amplitude=np.linspace(0.6, 0.3, n),
        frequency=np.linspace(2.0, 3.0, n),
        center=offset,
    )
    q0 = offset + np.linspace(0.3, -0.3, n)
    return Case(name, robot, traj, q0, path)


def paper_gains(robot: ftc.Robot) -> dict:
    """The Section 5 controllers on ``robot`` (gains spread over joints)."""
    n = robot.nv
    kp = np.linspace(50.0, 40.0, n)
    kd = np.linspace(25.0, 20.0, n)
    return {
        "FIDC": ftc.FIDC(robot, Kp=kp, Kd=kd, a1=0.5),
        "IDC": ftc.IDC(robot, Kp=kp, Kd=kd),
        "CTSM": ftc.CTSM(robot, beta=0.5, gamma=1.5, k1=25.0, k2=20.0, r=0.2),
        "CFPD+": ftc.CFPDPlus(robot, Kp=kp, Kd=kd, a1=0.5),
    }
