"""Reading the files users write: bounded, named, their keys checked.

``ftc study`` specs, ``ftc compare`` scenario files and ``ftc track``
gains files are all read here, and every file a user names (a URDF, a
rollout, a trajectory) is opened by :func:`open_regular`: a regular file
of a bounded size, checked on the opened descriptor before a byte is
read. ``/dev/zero`` was read until memory ran out, and a FIFO blocked the
reader for ever.
"""

from __future__ import annotations

import os
import stat
import sys
from pathlib import Path

from .exceptions import SettingError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

#: Largest file read [bytes]: pages of text, never a stray binary.
MAX_BYTES = 1 << 20


_KINDS = {
    stat.S_IFDIR: "a directory",
    stat.S_IFCHR: "a character device",
    stat.S_IFBLK: "a block device",
    stat.S_IFIFO: "a FIFO (named pipe)",
    stat.S_IFSOCK: "a socket",
}


def open_regular(
    path,
    what: str,
    error: type[Exception],
    max_bytes: int | None = None,
    hint: str = "",
):
    """Open a file for binary reading if it is a regular file.

    The file is opened without blocking (a FIFO with no writer would
    block the ``open`` itself) and checked on its descriptor, so what is
    checked is what is read.

    Args:
        path: The file.
        what: What it is, for messages (``"URDF"``).
        error: The error raised for a file that is not a regular file or
            is too large.
        max_bytes: Largest size accepted [bytes], or None.
        hint: What to do about a file above ``max_bytes``, appended to
            the message (``"; pass max_bytes= to read it"``).

    Returns:
        The open file (binary, blocking); close it (``with``).

    Raises:
        FileNotFoundError: If there is no such file (naming it).
        error: If it is a directory, a device, a FIFO or a socket, or is
            larger than ``max_bytes``.
    """
    path = Path(path)
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise FileNotFoundError(f"{what} not found: {path}") from None
    except IsADirectoryError:
        raise error(f"{path}: a {what} is a regular file; got a directory")
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = _KINDS.get(stat.S_IFMT(info.st_mode), "not a file")
            raise error(f"{path}: a {what} is a regular file; got {kind}")
        if max_bytes is not None and info.st_size > max_bytes:
            raise error(
                f"{path}: a {what} is at most {max_bytes} bytes; got "
                f"{info.st_size}{hint}"
            )
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_bytes(
    path, what: str, error: type[Exception], max_bytes: int, hint: str = ""
) -> bytes:
    """Return the bytes of a regular file of at most ``max_bytes``.

    Raises:
        FileNotFoundError: If there is no such file.
        error: As :func:`open_regular`, or if the file grew past
            ``max_bytes`` while it was read.
    """
    with open_regular(path, what, error, max_bytes, hint) as f:
        data = f.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise error(f"{path}: a {what} is at most {max_bytes} bytes{hint}")
    return data


def read_text(path, what: str, error: type[Exception] = SettingError) -> str:
    """Return the text of a UTF-8 file (a leading byte-order mark dropped).

    Args:
        path: The file.
        what: What it is, for messages (``"gains file"``).
        error: The error raised for a file that is not text of a size a
            user writes.

    Raises:
        FileNotFoundError: If there is no such file (the message names
            it).
        error: If it is not a regular file, is larger than
            :data:`MAX_BYTES` or not UTF-8.
    """
    path = Path(path)
    data = read_bytes(path, what, error, MAX_BYTES)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise error(f"{path}: a {what} is UTF-8 text: {err}") from None


def read_toml(path, what: str, keys) -> dict:
    """Return the top-level table of a TOML file.

    Args:
        path: The file.
        what: What it is, for messages (``"study spec"``).
        keys: The top-level keys it may have.

    Raises:
        FileNotFoundError: If the file does not exist (the message names
            it).
        SettingError: If it is larger than :data:`MAX_BYTES`, is not
            UTF-8 TOML, nests too deeply for the parser, or has a key
            outside ``keys``.
    """
    text = read_text(path, what)
    try:
        spec = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SettingError(f"{path} is not a TOML {what}: {err}") from None
    except RecursionError:
        # tomllib parses nested arrays and tables by recursion.
        raise SettingError(
            f"{path}: a {what} nests arrays or tables too deeply for the "
            "TOML parser; nothing it takes is nested more than a few levels"
        ) from None
    unknown = sorted(set(spec) - set(keys))
    if unknown:
        raise SettingError(
            f"{path}: unknown keys {unknown}; a {what} takes {sorted(keys)}"
        )
    return spec


def table(spec: dict, key: str, path) -> dict:
    """Return ``spec[key]`` (empty if absent), which must be a table."""
    value = spec.get(key, {})
    if not isinstance(value, dict):
        raise SettingError(f"{path}: {key} must be a table; got {value!r}")
    return value
