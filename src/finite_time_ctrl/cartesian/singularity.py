r"""What a singular task Jacobian means for a frame: a report to read.

Near a singularity the task Jacobian :math:`J`
(:mod:`~finite_time_ctrl.cartesian.kinematics`) loses rank: some task
direction needs joint velocities that grow without bound
(the differential IK) or an operational-space inertia
:math:`\Lambda = (J M^{-1} J^T)^{-1}` that does (the task-space law).
Instead of either, the library stops and says where it is: the
manipulability :math:`w = \sqrt{\det(J J^T)}` against its threshold, the
task direction that is lost (the left singular vector of the smallest
singular value) and the joint whose motion changes :math:`w` fastest
(the largest entry of :math:`\partial w / \partial q`, by central
differences), which is the joint to move away from the singularity (the
elbow of a stretched arm, a wrist joint that aligns two axes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kinematics as kin

#: What to do about a singularity on the way.
ADVICE = (
    "Keep the target away from this pose (a stretched or folded arm, "
    "aligned wrist axes)"
)
#: Default threshold on the manipulability below which the IK and the
#: task-space law stop: well below the Panda's and the UR5's workspace
#: values (0.02 to 0.1 for their full 6-D task), well above round-off.
MIN_MANIPULABILITY = 1e-3


@dataclass(frozen=True)
class SingularityReport:
    r"""Where a frame's task Jacobian is (close to) singular.

    Attributes:
        frame: The frame's name.
        t: Time of the configuration [s], or None.
        manipulability: :math:`\sqrt{\det(J J^T)}` of the task rows.
        threshold: The threshold it fell below.
        sigma_min: The smallest singular value of the task Jacobian.
        direction: The task direction lost, unit vector over ``axes``.
        axes: The task axes (names of ``x, y, z, rx, ry, rz``).
        joint: The joint whose motion changes the manipulability fastest.
        joint_value: That joint's coordinate [rad or m].
        gradient: :math:`\\partial w / \\partial v_j` per velocity, (nv,).
    """

    frame: str
    t: float | None
    manipulability: float
    threshold: float
    sigma_min: float
    direction: tuple
    axes: tuple
    joint: str
    joint_value: float
    gradient: tuple

    @property
    def message(self) -> str:
        """One paragraph that says what happened and what to do."""
        return f"{self.facts}. {ADVICE}, or lower min_manipulability"

    @property
    def facts(self) -> str:
        """What the report found, in one sentence."""
        when = "" if self.t is None else f" at t={self.t:.6g} s"
        lost = ", ".join(
            f"{a}={d:+.2f}" for a, d in zip(self.axes, self.direction)
        )
        return (
            f"the frame {self.frame!r} is near a singularity{when}: its "
            f"manipulability sqrt(det(J J^T)) is {self.manipulability:.3g}, "
            f"below {self.threshold:.3g} (smallest singular value "
            f"{self.sigma_min:.3g}); it cannot move along ({lost}); joint "
            f"{self.joint!r} (at {self.joint_value:.4g}) changes the "
            f"manipulability fastest"
        )


def singularity_report(robot, frame, q, *, rows, threshold, t=None):
    """Return the :class:`SingularityReport` of ``frame`` at ``q``.

    Args:
        robot: The robot.
        frame: The frame's name.
        q: The configuration, shape (nq,).
        rows: The task rows (indices into ``x, y, z, rx, ry, rz``).
        threshold: The manipulability threshold it is compared with.
        t: The time of ``q`` [s], or None.
    """
    model = robot.model
    data = model.createData()
    fid = kin.frame_id(robot, frame)
    J = kin.jacobian(model, data, fid, q)[rows]
    U, s, _ = np.linalg.svd(J, full_matrices=False)
    direction = U[:, -1] * np.sign(U[np.argmax(np.abs(U[:, -1])), -1])
    h = 1e-6  # [rad]: central differences, error ~h^2 |w'''|
    grad = np.empty(robot.nv)
    for j in range(robot.nv):
        dv = np.zeros(robot.nv)
        dv[j] = h
        up = kin.manipulability(
            kin.jacobian(model, data, fid, robot.integrate(q, dv))[rows]
        )
        down = kin.manipulability(
            kin.jacobian(model, data, fid, robot.integrate(q, -dv))[rows]
        )
        grad[j] = (up - down) / (2 * h)
    j = int(np.argmax(np.abs(grad)))
    names = robot.velocity_names
    joint_id = model.getJointId(names[j])
    joint_value = float(q[model.joints[joint_id].idx_q])
    return SingularityReport(
        frame=frame,
        t=None if t is None else float(t),
        manipulability=float(np.prod(s)),
        threshold=float(threshold),
        sigma_min=float(s[-1]),
        direction=tuple(float(x) for x in direction),
        axes=tuple(kin.AXES[r] for r in rows),
        joint=names[j],
        joint_value=joint_value,
        gradient=tuple(float(x) for x in grad),
    )
