"""Atomic outputs: files renamed into place, a run's manifest written last.

Two tools, used by ``Rollout.save``, the figures, ``ftc paper`` and
``ftc track``:

- :func:`atomic_write` writes one file to a temporary name in its own
  directory and renames it into place (:func:`os.replace`), so the final
  name holds the old bytes or the new ones, never a truncated mix.
- :class:`OutputDir` writes a run's files into a directory as one unit.
  It holds a lock (``.ftc.lock``, with the holder's PID) for the whole run,
  stages every file under a hidden directory inside the output directory,
  and on :meth:`~OutputDir.commit` renames the staged files into place and
  then writes ``manifest.json``: the files with their SHA-256 checksums and
  sizes, the settings, and whether the output is complete. A run that
  fails before its commit leaves the previous output as it was.

:func:`output_status` is the reader's side: it tells a complete output
directory from a partial one and checks every checksum.

These are POSIX semantics: a rename within one directory is atomic, and
the lock is an ``flock`` on the lock file, which the kernel releases when
its holder dies however it dies; a lock file left behind by a dead
process is therefore detected as stale and taken over.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import socket
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from ._signals import interrupts_deferred
from .exceptions import FiniteTimeCtrlError

#: Name of the manifest, written last by :meth:`OutputDir.commit`.
MANIFEST = "manifest.json"
#: Name of the lock file held for the whole run.
LOCK = ".ftc.lock"
#: Format of the manifest.
FORMAT = 1
_STAGING_PREFIX = ".ftc-staging-"


class OutputError(FiniteTimeCtrlError, OSError):
    """An output directory is in use by another run, or is not usable."""


def atomic_write(path, write: Callable) -> Path:
    """Write a file through a temporary name and rename it into place.

    The temporary file lives in the destination's directory (a rename
    across file systems would not be atomic); it is flushed to disk before
    the rename, and removed if ``write`` raises, so ``path`` keeps its
    previous content on any failure.

    Args:
        path: Destination.
        write: Called with a binary file object open for writing.

    Returns:
        ``path``, as a :class:`~pathlib.Path`.

    Raises:
        OSError: If the directory cannot be written (full disk, no
            permission); ``path`` is untouched.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(
        dir=path.parent, prefix=f".{path.name}.", suffix=".tmp"
    )
    try:
        # mkstemp creates 0600; give the file the mode open() would.
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return path


def atomic_write_text(path, text: str) -> Path:
    """Write UTF-8 text atomically (see :func:`atomic_write`)."""
    data = text.encode("utf-8")
    return atomic_write(path, lambda f: f.write(data))


class OutputStatus(NamedTuple):
    """What :func:`output_status` found in a directory.

    Attributes:
        state: ``"complete"``; ``"partial"`` (the manifest says so: an
            interrupted run, or a commit cut short by a hard kill);
            ``"corrupt"`` (the manifest says complete but a listed file is
            missing or its checksum differs); or ``"none"`` (no readable
            manifest).
        manifest: The manifest as read, or ``None``.
        problems: One line per file that does not match the manifest.
    """

    state: str
    manifest: dict | None
    problems: list


def output_status(directory) -> OutputStatus:
    """Tell a complete output directory from a partial one.

    Args:
        directory: A directory written by an :class:`OutputDir`.

    Returns:
        The :class:`OutputStatus`; every file the manifest lists is
        checked against its size and SHA-256.
    """
    directory = Path(directory)
    try:
        manifest = json.loads((directory / MANIFEST).read_text("utf-8"))
        files = manifest["files"]
        complete = manifest["complete"]
        if not isinstance(files, dict) or not isinstance(complete, bool):
            raise TypeError
    except (OSError, ValueError, KeyError, TypeError, RecursionError):
        return OutputStatus("none", None, [])
    problems = []
    for name, entry in files.items():
        path = directory / name
        if not path.is_file():
            problems.append(f"{name}: missing")
        elif _sha256(path) != entry.get("sha256"):
            problems.append(f"{name}: checksum differs from the manifest")
    if not complete:
        return OutputStatus("partial", manifest, problems)
    return OutputStatus(
        "corrupt" if problems else "complete", manifest, problems
    )


class OutputDir:
    """A run's output directory, written as one unit.

    Use it as a context manager. On entry it creates the directory, takes
    the lock and removes what dead runs left staged; files are written with
    :meth:`write` (or into :meth:`path`, then :meth:`add`) to the staging
    area; :meth:`commit` publishes them. Leaving the block without a
    commit (an exception, Ctrl-C) discards the staged files and leaves the
    directory's previous content, manifest included, as it was (a
    directory the run created is removed again).

    Args:
        directory: The output directory, created if missing.
        command: What is writing, e.g. ``"ftc track"``, for the lock and
            the manifest.
        settings: JSON-ready settings recorded in the manifest.

    Raises:
        OutputError: If the directory is the empty path, or another live
            process holds its lock (naming its PID).
        OSError: If the directory cannot be created (a file is in the
            way, no permission).
    """

    def __init__(self, directory, command: str, settings=None):
        """Remember where to write; nothing is touched before ``with``."""
        if str(directory) == "":
            raise OutputError(
                "the output directory is the empty path; give a directory "
                "name (use '.' for the current directory)"
            )
        self.directory = Path(directory)
        self.command = command
        self.settings = {} if settings is None else settings
        self._staged: dict[str, Path] = {}
        self._lock_fd = None
        self._staging = None
        self._created = False
        self._committed = False

    def __enter__(self) -> OutputDir:
        """Create the directory, take the lock, prepare the staging area."""
        # A file in the way: mkdir's FileExistsError names it.
        self._created = not self.directory.exists()
        self.directory.mkdir(parents=True, exist_ok=True)
        self._lock_fd = _acquire(self.directory / LOCK, self.command)
        try:
            for old in self.directory.glob(_STAGING_PREFIX + "*"):
                # Only the lock holder stages: these are a dead run's.
                shutil.rmtree(old, ignore_errors=True)
            self._staging = Path(
                tempfile.mkdtemp(
                    prefix=f"{_STAGING_PREFIX}{os.getpid()}-",
                    dir=self.directory,
                )
            )
        except BaseException:
            self._release()
            raise
        return self

    def __exit__(self, *exc) -> None:
        """Discard what was not committed and release the lock."""
        try:
            if self._staging is not None:
                shutil.rmtree(self._staging, ignore_errors=True)
                self._staging = None
        finally:
            self._release()
        if self._created and not self._committed:
            # A run that failed leaves no trace, not even a new directory.
            with contextlib.suppress(OSError):
                self.directory.rmdir()

    def path(self, name: str) -> Path:
        """Return the staging path of output file ``name``."""
        if Path(name).name != name or name in (MANIFEST, LOCK):
            raise OutputError(f"not an output file name: {name!r}")
        return self._staging / name

    def add(self, name: str) -> Path:
        """Register a file written to :meth:`path` as part of the output."""
        staged = self.path(name)
        if not staged.is_file():
            raise OutputError(f"{name} was not written to {staged}")
        self._staged[name] = staged
        return staged

    def write(self, name: str, write: Callable) -> Path:
        """Stage output file ``name``, written by ``write(binary_file)``."""
        atomic_write(self.path(name), write)
        return self.add(name)

    def write_text(self, name: str, text: str) -> Path:
        """Stage output file ``name`` holding UTF-8 ``text``."""
        atomic_write_text(self.path(name), text)
        return self.add(name)

    @property
    def staging(self) -> Path:
        """The hidden directory files are staged in until the commit."""
        return self._staging

    @property
    def names(self) -> list[str]:
        """The file names staged so far, in the order written."""
        return list(self._staged)

    def commit(self, *, complete: bool = True, **extra) -> Path:
        """Publish the staged files, then write the manifest.

        SIGINT and SIGTERM are held off until the commit is done. The old
        manifest is first replaced by one marked incomplete, so even a hard
        kill in the middle of the renames leaves a directory that says it
        is partial. Files an earlier run listed in its manifest and this
        run did not write are removed: the directory never mixes runs.

        Args:
            complete: Whether the run wrote everything it meant to.
            **extra: JSON-ready entries added to the manifest (e.g.
                ``missing``, ``note``).

        Returns:
            The manifest's path.
        """
        final = self.directory / MANIFEST
        with interrupts_deferred():
            previous = output_status(self.directory).manifest or {}
            files = {
                name: {"sha256": _sha256(p), "bytes": p.stat().st_size}
                for name, p in self._staged.items()
            }
            manifest = {
                "format": FORMAT,
                "command": self.command,
                "complete": False,
                "files": files,
                "settings": self.settings,
                "pid": os.getpid(),
                "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                **extra,
            }
            atomic_write_text(final, _dumps(manifest))
            for name, staged in self._staged.items():
                os.replace(staged, self.directory / name)
            for name in previous.get("files") or {}:
                if name not in files and Path(name).name == name:
                    with contextlib.suppress(OSError):
                        (self.directory / name).unlink()
            _fsync_dir(self.directory)
            manifest["complete"] = bool(complete)
            atomic_write_text(final, _dumps(manifest))
            self._committed = True
        return final

    def _release(self) -> None:
        if self._lock_fd is None:
            return
        with contextlib.suppress(OSError):
            os.unlink(self.directory / LOCK)
        os.close(self._lock_fd)
        self._lock_fd = None


def _acquire(path: Path, command: str) -> int:
    """Take the lock file's ``flock``; return its descriptor.

    Raises:
        OutputError: If a live process holds it.
    """
    import fcntl

    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _read_holder(fd)
            os.close(fd)
            raise OutputError(
                f"{path.parent} is being written by {holder} (lock file "
                f"{path}); wait for it to finish or choose another --out"
            ) from None
        except BaseException:
            os.close(fd)
            raise
        # The holder before us may have unlinked the file after we opened
        # it: then our lock is on a dead inode, and we try again.
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    # A lock file we could lock was a stale one (its holder died) or new.
    info = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "command": command,
        "since": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    os.ftruncate(fd, 0)
    os.pwrite(fd, json.dumps(info).encode(), 0)
    return fd


def _read_holder(fd) -> str:
    try:
        info = json.loads(os.pread(fd, 4096, 0) or b"{}")
        return f"{info['command']} (PID {int(info['pid'])})"
    except (OSError, ValueError, KeyError, TypeError):
        return "another process (its PID is not written yet)"


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _dumps(obj) -> str:
    return json.dumps(obj, indent=2, allow_nan=False) + "\n"


def _fsync_dir(directory: Path) -> None:
    fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
