"""A trajectory read from ``(t, q)`` samples, in memory or from a file."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pinocchio as pin

from .._npz import NpzArchive, check_real
from .._user_files import read_bytes
from ..exceptions import ShapeError, TrajectoryError
from ._cubic import cubic_evaluate, cubic_moments
from ._offset import OffsetTrajectory, offsets_between
from .spline import check_samples

#: Largest trajectory file read by :meth:`SampledTrajectory.from_file`
#: [bytes]: for a CSV its size on disk, for a ``.npz`` the size of its
#: arrays once read. 64 MiB is about 1.7 million samples of a 2-joint arm
#: as CSV; raise it with ``max_bytes=``.
MAX_FILE_BYTES = 64 * 2**20


class SampledTrajectory(OffsetTrajectory):
    r"""A reference interpolated through ``(t, q)`` samples.

    Velocity and acceleration are the analytic derivatives of a natural
    cubic spline through the samples (C2, zero acceleration at both ends),
    not finite differences; the samples should be smooth, since the spline
    passes through every one of them and so follows their noise.

    Args:
        robot: The robot.
        t: Sample times, strictly increasing, shape (N,), N >= 2 [s].
        q: Configurations, shape (N, nq); for a robot with continuous
            joints also shape (N, nv) of joint angles, read as offsets
            from the neutral configuration.

    Raises:
        ShapeError: If ``q`` has neither shape.
        TrajectoryError: If times are not strictly increasing or a sample
            is not finite.
    """

    def __init__(self, robot, t, q, *, _lines=None):
        """Check the samples and fit the spline."""
        t = np.asarray(t, dtype=float)
        q = np.asarray(q, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise TrajectoryError(
                f"t must be a 1-D array of at least 2 times; got shape "
                f"{t.shape}"
            )
        widths = {robot.nq, robot.nv}
        if q.ndim != 2 or q.shape[0] != t.size or q.shape[1] not in widths:
            raise ShapeError(
                f"q has shape {q.shape} but {t.size} samples of a robot "
                f"with nq={robot.nq} need shape ({t.size}, {robot.nq})"
                + (
                    f" or ({t.size}, {robot.nv}) of joint angles"
                    if robot.nq != robot.nv
                    else ""
                )
            )
        check_samples(t, q, "sample", _lines)
        if q.shape[1] != robot.nq:  # angles of a non-Euclidean robot
            q0 = robot.neutral()
            q = np.array([pin.integrate(robot.model, q0, x) for x in q])
        super().__init__(robot, q[0])
        self.times = t
        self._y = offsets_between(robot, q)
        self._m = cubic_moments(t, self._y)
        self.t_start, self.t_end = float(t[0]), float(t[-1])
        self.source = None

    @classmethod
    def from_file(
        cls, robot, path, *, max_bytes: int = MAX_FILE_BYTES
    ) -> SampledTrajectory:
        """Read samples from a CSV or ``.npz`` file.

        A CSV is UTF-8 text with one sample per line, ``t, q_1, ..., q_n``
        (n = nq, or nv joint angles); an optional first line of column
        names (no number in it), blank lines and lines starting with ``#``
        are skipped. A ``.npz`` holds real arrays ``t`` (N,) and ``q``
        (N, n), read only after their headers are checked.

        Args:
            robot: The robot.
            path: The file.
            max_bytes: Largest file accepted [bytes]: a CSV's size, or the
                size of a ``.npz``'s arrays once read; default
                :data:`MAX_FILE_BYTES`.

        Raises:
            FileNotFoundError: If the file does not exist.
            TrajectoryError: If the file is larger than ``max_bytes``, is
                not UTF-8 text or not a ``.npz``, or a line or array is
                malformed; the message gives the file and line.
            ShapeError: If ``q`` has the wrong number of columns.
        """
        path = Path(path)
        if path.suffix.lower() == ".npz":
            t, q, lines = _read_npz(path, max_bytes)
        else:
            t, q, lines = read_csv_samples(
                path, {robot.nq, robot.nv}, max_bytes
            )
        try:
            traj = cls(robot, t, q, _lines=lines)
        except (TrajectoryError, ShapeError) as err:
            raise type(err)(f"{path}: {err}") from None
        traj.source = str(path)
        return traj

    def _offsets(self, t):
        return cubic_evaluate(self.times, self._y, self._m, t)

    def __repr__(self):
        """Show the samples' span and origin."""
        return (
            f"SampledTrajectory(N={self.times.size}, "
            f"t=[{self.t_start}, {self.t_end}], source={self.source!r})"
        )


def _read_npz(path, max_bytes):
    t, q = read_npz_samples(path, "q", max_bytes, "trajectory")
    return t, q, None


def read_npz_samples(path, name, max_bytes, what, width=None):
    """Return ``(t, values)`` of a ``.npz`` holding arrays ``t`` and ``name``.

    The headers are checked (real numbers, ``t`` of shape (N,), ``name``
    of (N,) or (N, n), ``n == width`` if given, at most ``max_bytes`` in
    all) before a byte of data is read; one-column values come back as
    (N, 1).

    Args:
        path: The file.
        name: The values' array (``"q"``, ``"pose"``).
        max_bytes: The largest arrays read [bytes].
        what: What the file is, for messages (``"trajectory"``).
        width: The number of values a sample must have, or None.

    Raises:
        TrajectoryError: If an array is missing, not real, of another
            shape, or too large.
    """
    shape = "(N, n)" if width is None else f"(N, {width})"
    with NpzArchive(path, TrajectoryError, f"{what} .npz") as archive:
        missing = [k for k in ("t", name) if k not in archive.names]
        if missing:
            raise TrajectoryError(
                f"{path}: a {what} .npz needs arrays t (N,) and {name} "
                f"{shape}; missing {', '.join(missing)} (has "
                f"{', '.join(archive.names) or 'none'})"
            )
        t, x = archive.header("t"), archive.header(name)
        for header in (t, x):
            check_real(archive, header, kinds="iuf")
        wide = len(x.shape) == 2 and (width is None or x.shape[1] == width)
        flat = width is None and len(x.shape) == 1
        if len(t.shape) != 1 or not (wide or flat):
            raise TrajectoryError(
                f"{path}: t must have shape (N,) and {name} shape {shape}; "
                f"got {t.shape} and {x.shape}"
            )
        if t.nbytes + x.nbytes > max_bytes:
            raise TrajectoryError(
                f"{path}: its arrays t {t.shape} and {name} {x.shape} take "
                f"{t.nbytes + x.nbytes} bytes, more than the limit of "
                f"{max_bytes} bytes; pass max_bytes= to read them"
            )
        t = np.asarray(archive.read(t), dtype=float)
        x = np.asarray(archive.read(x), dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    return t, x


def read_csv_samples(path, widths, max_bytes, columns="joint values"):
    """Return ``(t, values, lines)`` of a CSV of ``t, x_1, ..., x_n`` rows.

    Args:
        path: The file (a regular file of at most ``max_bytes``, checked on
            the opened descriptor before a byte is read).
        widths: The numbers n of values a row may have.
        max_bytes: The largest file read [bytes].
        columns: What the values are, for messages.
    """
    rows, lines = [], []
    data = read_bytes(
        path,
        "trajectory file",
        TrajectoryError,
        max_bytes,
        "; pass max_bytes= to read it, or decimate the samples",
    )
    try:
        text = data.decode("utf-8-sig")
        _parse_csv(
            path, io.StringIO(text, newline=""), widths, rows, lines, columns
        )
    except UnicodeDecodeError as err:
        raise TrajectoryError(
            f"{path}: not UTF-8 text (byte {err.start}: {err.reason}); a "
            "trajectory CSV is UTF-8 text, one sample 't, q_1, ..., q_n' "
            "per line"
        ) from None
    except csv.Error as err:
        raise TrajectoryError(
            f"{path}: not a CSV file ({err}); expected one sample "
            "'t, q_1, ..., q_n' per line"
        ) from None
    if len(rows) < 2:
        raise TrajectoryError(
            f"{path}: needs at least 2 samples; found {len(rows)}"
        )
    data = np.array(rows)
    return data[:, 0], data[:, 1:], lines


def _parse_csv(path, handle, widths, rows, lines, columns):
    header_seen = False
    for number, row in enumerate(csv.reader(handle), start=1):
        cells = [c.strip() for c in row]
        if not cells or not any(cells) or cells[0].startswith("#"):
            continue
        try:
            values = [float(c) for c in cells]
        except ValueError:
            # A header is the first line, with no number in it.
            if (
                not rows
                and not header_seen
                and not any(_is_float(c) for c in cells)
            ):
                header_seen = True
                continue
            bad = next(c for c in cells if not _is_float(c))
            raise TrajectoryError(
                f"{path} line {number}: {bad!r} is not a number"
            ) from None
        n = len(values) - 1
        if n not in widths:
            want = " or ".join(str(w) for w in sorted(widths))
            raise TrajectoryError(
                f"{path} line {number}: {len(values)} columns; expected "
                f"t then {want} {columns}"
            )
        if rows and n != len(rows[0]) - 1:
            raise TrajectoryError(
                f"{path} line {number}: {len(values)} columns, but the "
                f"first sample has {len(rows[0])}"
            )
        rows.append(values)
        lines.append(number)


def _is_float(text):
    try:
        float(text)
    except ValueError:
        return False
    return True
