"""A path through timed poses: cubic splines of position and rotation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from ..exceptions import ShapeError, TrajectoryError
from ..trajectories._cubic import cubic_evaluate, cubic_moments
from ..trajectories.spline import check_samples
from .circle import check_rotation
from .pose_path import PosePath, Poses

#: Largest pose file read [bytes] (as for joint trajectories).
MAX_FILE_BYTES = 64 * 2**20
#: The columns of a pose file after the time: position, then the unit
#: quaternion (x, y, z, w), Eigen's and ROS's order.
COLUMNS = ("x", "y", "z", "qx", "qy", "qz", "qw")


class PoseSamples(PosePath):
    r"""A path through timed poses, twice differentiable between them.

    Positions are interpolated by natural cubic splines; orientations by
    a natural cubic spline of the rotation vector
    :math:`r_k = \log_3(R_0^T R_k)` relative to the first pose,
    :math:`R(t) = R_0 \exp_3(r(t))`. Both pass through every sample.
    Consecutive samples must turn by less than :math:`\pi` about the
    first pose's frame (so the rotation vectors are continuous).

    Args:
        times: Sample times, strictly increasing, shape (K,), K >= 2 [s].
        positions: The frame's origin, shape (K, 3) [m].
        rotations: Its orientation, shape (K, 3, 3), or unit quaternions
            (K, 4) in (x, y, z, w) order.

    Raises:
        ShapeError: If the arrays do not have those shapes.
        TrajectoryError: If times are not increasing, a value is not
            finite, a rotation is not one, or the orientation turns by
            :math:`\pi` or more from the first sample.
    """

    def __init__(self, times, positions, rotations):
        """Check the samples and fit the splines."""
        t = np.asarray(times, dtype=float)
        p = np.asarray(positions, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise TrajectoryError(
                f"times must be a 1-D array of at least 2 times; got shape "
                f"{t.shape}"
            )
        if p.shape != (t.size, 3):
            raise ShapeError(
                f"positions has shape {p.shape}; expected ({t.size}, 3)"
            )
        R = _rotations(rotations, t.size)
        check_samples(t, np.hstack([p, R.reshape(t.size, 9)]), "pose")
        self.times = t
        self.t_start, self.t_end = float(t[0]), float(t[-1])
        self._R0 = R[0]
        r = np.array([pin.log3(self._R0.T @ Rk) for Rk in R])
        turn = np.linalg.norm(r, axis=1)
        if turn.max() > np.pi - 1e-6:
            k = int(np.argmax(turn))
            raise TrajectoryError(
                f"pose {k} turns by {turn[k]:.4g} rad from the first pose; "
                "a path of poses turns by less than pi from its first "
                "orientation (split the path, or sample it more densely)"
            )
        y = np.hstack([p, r])
        self._y = y
        self._m = cubic_moments(t, y)
        self.source = None

    def evaluate(self, t) -> Poses:
        """Return the poses at times ``t`` inside the samples."""
        y = cubic_evaluate(self.times, self._y, self._m, np.asarray(t))[0]
        R = np.array([self._R0 @ pin.exp3(r) for r in y[:, 3:]])
        return Poses(y[:, :3].copy(), R)

    @classmethod
    def from_file(cls, path, *, max_bytes: int = MAX_FILE_BYTES):
        """Read timed poses from a CSV or ``.npz`` file.

        A CSV has one pose per line, ``t, x, y, z, qx, qy, qz, qw`` (time
        [s], position [m], unit quaternion); a first line of column names,
        blank lines and ``#`` comments are skipped. A ``.npz`` holds real
        arrays ``t`` (K,) and ``pose`` (K, 7) of the same columns.

        Raises:
            FileNotFoundError: If there is no such file.
            TrajectoryError: If the file is too large, not UTF-8 or not a
                ``.npz``, or a line or array is malformed; the message gives
                the file and the line.
            ShapeError: If the arrays have the wrong shapes.
        """
        from ..trajectories.sampled import read_csv_samples

        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"pose file not found: {path}")
        if path.suffix.lower() == ".npz":
            t, values = _read_npz(path, max_bytes)
        else:
            t, values, _ = read_csv_samples(
                path, {7}, max_bytes, "pose values (x, y, z, qx, qy, qz, qw)"
            )
        try:
            out = cls(t, values[:, :3], values[:, 3:])
        except (TrajectoryError, ShapeError) as err:
            raise type(err)(f"{path}: {err}") from None
        out.source = str(path)
        return out

    def to_file(self, path) -> Path:
        """Write the samples as a pose CSV that :meth:`from_file` reads."""
        p, R = self.evaluate(self.times)
        quat = np.array([pin.Quaternion(Rk).coeffs() for Rk in R])
        rows = np.hstack([self.times[:, None], p, quat])
        path = Path(path)
        header = "t," + ",".join(COLUMNS)
        np.savetxt(path, rows, delimiter=",", header=header, comments="")
        return path

    def __repr__(self) -> str:
        """Show the samples' span and origin."""
        return (
            f"PoseSamples(K={self.times.size}, t=[{self.t_start}, "
            f"{self.t_end}], source={self.source!r})"
        )


def _rotations(rotations, k) -> np.ndarray:
    R = np.asarray(rotations, dtype=float)
    if R.shape == (k, 4):
        norms = np.linalg.norm(R, axis=1)
        bad = np.flatnonzero(~(np.abs(norms - 1.0) <= 1e-6))
        if bad.size:
            raise TrajectoryError(
                f"quaternion {int(bad[0])} has norm {norms[bad[0]]!r}; a "
                "pose's (qx, qy, qz, qw) is a unit quaternion (to 1e-6)"
            )
        return np.array(
            [
                pin.Quaternion(*np.roll(x / np.linalg.norm(x), 1)).matrix()
                for x in R
            ]
        )
    if R.shape != (k, 3, 3):
        raise ShapeError(
            f"rotations has shape {R.shape}; expected ({k}, 3, 3) matrices "
            f"or ({k}, 4) quaternions (x, y, z, w)"
        )
    return np.array(
        [check_rotation(Rk, f"rotation {i}") for i, Rk in enumerate(R)]
    )


def _read_npz(path, max_bytes):
    from ..trajectories.sampled import read_npz_samples

    t, pose = read_npz_samples(path, "pose", max_bytes, "pose", width=7)
    if pose.shape[0] != t.shape[0]:
        raise ShapeError(
            f"{path}: t has {t.shape[0]} samples but pose has {pose.shape[0]}"
        )
    return t, pose
