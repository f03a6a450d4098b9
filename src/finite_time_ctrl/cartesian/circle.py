"""A circle at constant speed with the frame's orientation held."""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import TrajectoryError
from .pose_path import PosePath, Poses


class Circle(PosePath):
    r"""The frame's origin on a circle at constant speed, orientation held.

    .. math:: p(t) = c + r\,(\cos(2\pi f t + \varphi)\,u
              + \sin(2\pi f t + \varphi)\,w), \qquad R(t) = R_0

    with :math:`(u, w)` an orthonormal basis of the plane normal to ``n``
    (:math:`u \times w = n`, so the motion turns counter-clockwise about
    ``n``).

    Args:
        center: The circle's centre c, shape (3,) [m].
        radius: Its radius r > 0 [m].
        frequency: Turns per second f > 0 [Hz].
        rotation: The orientation held, (3, 3); identity if omitted.
        normal: The plane's normal n, shape (3,); default ``(0, 0, 1)``
            (a horizontal circle).
        phase: The angle at t = 0, :math:`\varphi` [rad].
        t_end: The path's end [s] (``inf``: for ever).

    Raises:
        TrajectoryError: If the radius or frequency is not a finite number
            > 0, the normal is zero, or the rotation is not a rotation.
    """

    def __init__(
        self,
        center,
        radius,
        frequency,
        *,
        rotation=None,
        normal=(0.0, 0.0, 1.0),
        phase=0.0,
        t_end=np.inf,
    ):
        """Check the circle (see the class docstring)."""
        for name, value in (("radius", radius), ("frequency", frequency)):
            if not (math.isfinite(float(value)) and float(value) > 0):
                raise TrajectoryError(
                    f"{name} must be a finite number > 0; got {value!r}"
                )
        n = np.asarray(normal, dtype=float).reshape(3)
        if not np.linalg.norm(n) > 0:
            raise TrajectoryError(f"normal must be non-zero; got {normal!r}")
        n = n / np.linalg.norm(n)
        seed = np.eye(3)[int(np.argmin(np.abs(n)))]
        u = np.cross(seed, n)
        u /= np.linalg.norm(u)
        self.center = np.asarray(center, dtype=float).reshape(3)
        self.radius = float(radius)
        self.frequency = float(frequency)
        self.normal = n
        self.basis = (u, np.cross(n, u))
        self.rotation = check_rotation(
            np.eye(3) if rotation is None else rotation, "rotation"
        )
        self.phase = float(phase)
        self.t_start, self.t_end = 0.0, float(t_end)

    @classmethod
    def starting_at(cls, position, rotation, radius, frequency, **kwargs):
        """Return the circle that starts (t = 0) at ``position``.

        Its centre is ``radius`` away along the basis vector u: the frame
        starts on the circle, moving along w.

        Args:
            position: The start, shape (3,) [m].
            rotation: The orientation held, (3, 3).
            radius: The radius [m].
            frequency: Turns per second [Hz].
            **kwargs: ``normal`` and ``t_end`` of the class.
        """
        probe = cls(np.zeros(3), radius, frequency, **kwargs)
        center = np.asarray(position, float) - probe.radius * probe.basis[0]
        return cls(center, radius, frequency, rotation=rotation, **kwargs)

    def evaluate(self, t) -> Poses:
        """Return the poses at times ``t`` [s] (see the class docstring)."""
        angle = 2 * math.pi * self.frequency * np.asarray(t) + self.phase
        u, w = self.basis
        p = self.center + self.radius * (
            np.cos(angle)[:, None] * u + np.sin(angle)[:, None] * w
        )
        R = np.broadcast_to(self.rotation, (len(p), 3, 3)).copy()
        return Poses(p, R)

    def __repr__(self) -> str:
        """Show the circle."""
        c = np.array2string(self.center, precision=4, separator=", ")
        n = np.array2string(self.normal, precision=3, separator=", ")
        return (
            f"Circle(center={c}, radius={self.radius!r}, "
            f"frequency={self.frequency!r}, normal={n})"
        )


def check_rotation(R, name: str) -> np.ndarray:
    """Return ``R`` as a (3, 3) rotation matrix, or raise naming it.

    Raises:
        TrajectoryError: If ``R`` is not a proper rotation (orthonormal to
            1e-9, determinant +1).
    """
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise TrajectoryError(f"{name} must be a finite (3, 3) matrix")
    off = float(np.abs(R.T @ R - np.eye(3)).max())
    if off > 1e-9 or np.linalg.det(R) < 0:
        raise TrajectoryError(
            f"{name} must be a rotation (R^T R = I to 1e-9, det R = +1); "
            f"|R^T R - I| = {off:.3g}, det R = {np.linalg.det(R):.6g}"
        )
    return R
