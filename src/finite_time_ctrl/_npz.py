"""Reading ``.npz`` archives without trusting them.

``np.load`` inflates whatever an archive declares: a 7.8 MB zip of zeros
declaring an 8 GB array is read in full, a complex array loses its
imaginary part on ``asarray(float)``, and a truncated file raises
``BadZipFile``, ``EOFError`` or ``ValueError`` from deep inside numpy.
:class:`NpzArchive` reads each member's ``.npy`` header first (shape,
dtype, byte order), lets the caller check it against what the file should
hold, and only then reads the array, so every failure is one library error
naming the file and what was expected.
"""

from __future__ import annotations

import lzma
import math
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Longest ``.npy`` header accepted [bytes] (numpy's own default).
_MAX_HEADER = 10_000
#: numpy's errors from a malformed archive or member.
_READ_ERRORS = (
    zipfile.BadZipFile,
    zipfile.LargeZipFile,
    EOFError,
    ValueError,
    KeyError,
    TypeError,
    OSError,
    NotImplementedError,  # an unsupported compression method
    RuntimeError,  # an encrypted member
    zlib.error,
    lzma.LZMAError,
    UnicodeDecodeError,
    RecursionError,
)


@dataclass(frozen=True)
class Header:
    """What a ``.npy`` member declares, read before its data.

    Attributes:
        name: Array name (the member without ``.npy``).
        shape: Declared shape.
        dtype: Declared dtype.
        nbytes: Bytes the array takes once read.
    """

    name: str
    shape: tuple[int, ...]
    dtype: np.dtype
    nbytes: int


class NpzArchive:
    """An ``.npz`` file opened for checked reading; use it as a context.

    Args:
        path: The file.
        error: Exception class raised for every malformed input (a
            :class:`~finite_time_ctrl.exceptions.FiniteTimeCtrlError`).
        what: Noun for messages, e.g. ``"rollout"``.

    Raises:
        FileNotFoundError: If there is no such file.
        error: If the file is not a regular file (a device, a FIFO) or
            not a zip archive of ``.npy`` members.
    """

    def __init__(self, path, error, what: str):
        """Open the archive and read its table of contents."""
        from ._user_files import open_regular

        self.path = Path(path)
        self.error = error
        self.what = what
        self._file = open_regular(self.path, what, error)
        try:
            self._zip = zipfile.ZipFile(self._file)
        except _READ_ERRORS as err:
            self._file.close()
            raise self._fail(
                f"not a .npz (zip) archive ({type(err).__name__}: {err})"
            ) from None
        self.members = {}
        for info in self._zip.infolist():
            name = info.filename
            if name.endswith(".npy"):
                self.members[name[:-4]] = info

    def __enter__(self):
        """Return the archive."""
        return self

    def __exit__(self, *exc):
        """Close the file."""
        self._zip.close()
        self._file.close()

    def _fail(self, reason: str) -> Exception:
        return self.error(f"{self.path}: {reason}; expected a {self.what}")

    @property
    def names(self) -> list[str]:
        """Names of the arrays in the archive."""
        return list(self.members)

    def header(self, name: str) -> Header:
        """Return the declared shape and dtype of array ``name``.

        Raises:
            error: If the member is missing or its header is malformed.
        """
        info = self.members.get(name)
        if info is None:
            raise self._fail(f"it has no array {name!r}")
        try:
            with self._zip.open(info) as fp:
                version = np.lib.format.read_magic(fp)
                if version == (1, 0):
                    read = np.lib.format.read_array_header_1_0
                elif version == (2, 0):
                    read = np.lib.format.read_array_header_2_0
                else:
                    raise ValueError(f"unsupported .npy version {version}")
                shape, _, dtype = read(fp, max_header_size=_MAX_HEADER)
        except _READ_ERRORS as err:
            raise self._fail(
                f"array {name!r} has a malformed .npy header "
                f"({type(err).__name__}: {err})"
            ) from None
        count = math.prod(shape)
        return Header(name, tuple(shape), dtype, count * dtype.itemsize)

    def read(self, header: Header) -> np.ndarray:
        """Read the array whose header was checked.

        Raises:
            error: If the data are truncated or corrupt.
        """
        info = self.members[header.name]
        try:
            with self._zip.open(info) as fp:
                array = np.lib.format.read_array(
                    fp, allow_pickle=False, max_header_size=_MAX_HEADER
                )
        except _READ_ERRORS as err:
            raise self._fail(
                f"array {header.name!r} cannot be read "
                f"({type(err).__name__}: {err})"
            ) from None
        if array.shape != header.shape or array.dtype != header.dtype:
            raise self._fail(
                f"array {header.name!r} changed between its header and its "
                "data"
            )
        return array


def check_real(archive: NpzArchive, header: Header, kinds="biuf") -> None:
    """Refuse an array whose dtype is not a real number (or bool) type.

    Complex arrays would lose their imaginary part, object arrays need
    pickle, strings are not numbers.

    Args:
        archive: The archive, for messages.
        header: The array's header.
        kinds: Accepted ``dtype.kind`` letters.

    Raises:
        archive.error: If the dtype is of another kind.
    """
    if header.dtype.kind not in kinds or header.dtype.fields is not None:
        raise archive._fail(
            f"array {header.name!r} has dtype {header.dtype.str!r}; it must "
            f"hold real numbers (dtype kind in {kinds!r})"
        )
