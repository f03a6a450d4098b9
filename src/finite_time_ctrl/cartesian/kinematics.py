r"""A frame's pose, task Jacobian and drift on a robot (Pinocchio).

The task coordinates of a frame are its origin's position in the world
frame and its orientation; their rates are the origin's linear velocity
in the world frame and the angular velocity in the frame itself:

.. math:: \dot p = J_p(q)\,\dot q, \qquad \omega = J_\omega(q)\,\dot q,

with :math:`J_p` the linear rows of Pinocchio's ``LOCAL_WORLD_ALIGNED``
frame Jacobian and :math:`J_\omega` the angular rows of its ``LOCAL``
one. The split makes the position error an exact double integrator,
:math:`\ddot p = J_p \ddot q + \dot J_p \dot q`; the drift
:math:`\dot J \dot q` is the frame's acceleration at zero joint
acceleration (classical for the linear part).
"""

from __future__ import annotations

import difflib

import numpy as np
import pinocchio as pin

from ..exceptions import ModelError

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_LOCAL = pin.ReferenceFrame.LOCAL
#: The six task axes, in the order of the task vector.
AXES = ("x", "y", "z", "rx", "ry", "rz")


def frame_id(robot, frame: str) -> int:
    """Return the Pinocchio index of the frame named ``frame``.

    Raises:
        ModelError: If the robot has no such frame (the message lists
            close names).
    """
    model = robot.model
    if not isinstance(frame, str) or not model.existFrame(frame):
        names = [f.name for f in model.frames]
        close = difflib.get_close_matches(str(frame), names, n=3)
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise ModelError(
            f"robot {robot.name!r} has no frame {frame!r}{hint}; "
            f"its frames include {', '.join(names[-6:])}"
        )
    return int(model.getFrameId(frame))


def axis_rows(axes) -> np.ndarray:
    """Return the task rows of ``axes`` (names of :data:`AXES`), in order.

    Raises:
        SettingError: If an axis is unknown, repeated or none is given.
    """
    from ..exceptions import SettingError

    if isinstance(axes, str):
        axes = (axes,) if axes in AXES else tuple(axes.split(","))
    axes = tuple(str(a).strip() for a in axes)
    bad = [a for a in axes if a not in AXES]
    if bad or not axes or len(set(axes)) != len(axes):
        raise SettingError(
            f"axes must be distinct names among {', '.join(AXES)}; got "
            f"{', '.join(axes) or 'none'}"
        )
    return np.array(sorted(AXES.index(a) for a in axes))


def pose(model, data, fid, q):
    """Return the frame's position (3,) [m] and rotation (3, 3) at ``q``."""
    pin.framesForwardKinematics(model, data, q)
    placement = data.oMf[fid]
    return placement.translation.copy(), placement.rotation.copy()


def poses(robot, frame: str, q):
    """Return the frame's positions (N, 3) [m] and rotations (N, 3, 3).

    Args:
        robot: The robot.
        frame: The frame's name.
        q: Configurations, shape (N, nq).

    Raises:
        ModelError: If the robot has no such frame.
    """
    fid = frame_id(robot, frame)
    model, data = robot.model, robot.model.createData()
    q = np.atleast_2d(np.asarray(q, dtype=float))
    p = np.empty((len(q), 3))
    R = np.empty((len(q), 3, 3))
    for k, qk in enumerate(q):
        p[k], R[k] = pose(model, data, fid, qk)
    return p, R


def jacobian(model, data, fid, q) -> np.ndarray:
    r"""Return the task Jacobian :math:`[J_p; J_\omega]` (6, nv) at ``q``.

    Also leaves ``data`` with the placements at ``q``.
    """
    J = pin.computeFrameJacobian(model, data, q, fid, _LWA)
    R = data.oMf[fid].rotation
    out = J.copy()
    out[3:] = R.T @ J[3:]
    return out


def state(model, data, fid, q, v, a):
    """Return the frame's task state at ``(q, v, a)``.

    Returns:
        ``(p, R, pdot, omega, pddot, omegadot)``: the position (3,) [m],
        rotation (3, 3), linear velocity in the world frame (3,) [m/s],
        angular velocity in the frame (3,) [rad/s], and their
        derivatives (classical linear acceleration) [m/s^2], [rad/s^2].
    """
    pin.forwardKinematics(model, data, q, v, a)
    pin.updateFramePlacement(model, data, fid)
    placement = data.oMf[fid]
    twist = pin.getFrameVelocity(model, data, fid, _LOCAL)
    lin = pin.getFrameVelocity(model, data, fid, _LWA).linear
    acc_lin = pin.getFrameClassicalAcceleration(model, data, fid, _LWA).linear
    acc_ang = pin.getFrameAcceleration(model, data, fid, _LOCAL).angular
    return (
        placement.translation.copy(),
        placement.rotation.copy(),
        lin.copy(),
        twist.angular.copy(),
        acc_lin.copy(),
        acc_ang.copy(),
    )


def rotation_errors(R_d, R) -> np.ndarray:
    r"""Return :math:`\log_3(R_d^T R)` per sample, (N, 3) [rad].

    Args:
        R_d: Desired rotations, shape (N, 3, 3).
        R: Rotations, shape (N, 3, 3).
    """
    rel = np.einsum("nji,njk->nik", R_d, R)
    return np.array([pin.log3(r) for r in rel])


def manipulability(J) -> float:
    r"""Return :math:`\sqrt{\det(J J^T)}`, the product of J's singular values.

    Args:
        J: A task Jacobian, shape (m, nv).
    """
    s = np.linalg.svd(J, compute_uv=False)
    return float(np.prod(s))
