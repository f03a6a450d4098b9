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

The directory is a local one (POSIX semantics: a rename within one
directory is atomic, and the lock is an ``flock`` on the lock file, which
the kernel releases when its holder dies however it dies, so a lock file
left behind by a dead process is detected as stale and taken over; the
lock file is never opened through a symbolic link) or, given as a URL, an
object store through fsspec (``s3://bucket/prefix``; see
:mod:`finite_time_ctrl._storage`): there each file is uploaded whole and
the manifest, marked incomplete first, is completed last.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from ._critical import critical
from ._storage import open_store
from ._storage.atomic import atomic_write, atomic_write_text
from ._storage.local import STAGING_PREFIX as _STAGING_PREFIX
from .exceptions import OutputError

#: Name of the manifest, written last by :meth:`OutputDir.commit`.
MANIFEST = "manifest.json"
#: Name of the lock file held for the whole run.
LOCK = ".ftc.lock"
#: Format of the manifest.
FORMAT = 1

__all__ = [
    "FORMAT",
    "LOCK",
    "MANIFEST",
    "OutputDir",
    "OutputError",
    "OutputStatus",
    "atomic_write",
    "atomic_write_text",
    "output_status",
]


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
        directory: A directory (or object store URL) written by an
            :class:`OutputDir`.

    Returns:
        The :class:`OutputStatus`; every file the manifest lists is
        checked against its size and SHA-256.
    """
    store = open_store(directory)
    manifest = read_manifest(store)
    if manifest is None:
        return OutputStatus("none", None, [])
    problems = []
    for name, entry in manifest["files"].items():
        try:
            with store.open(name) as f:
                digest = _sha256_of(f)
        except (OSError, OutputError):
            problems.append(f"{name}: missing")
            continue
        if not isinstance(entry, dict) or digest != entry.get("sha256"):
            problems.append(f"{name}: checksum differs from the manifest")
    if not manifest["complete"]:
        return OutputStatus("partial", manifest, problems)
    return OutputStatus(
        "corrupt" if problems else "complete", manifest, problems
    )


def read_manifest(store) -> dict | None:
    """Return a store's manifest, or ``None`` if it has no readable one."""
    try:
        manifest = json.loads(store.read_bytes(MANIFEST).decode("utf-8"))
        files = manifest["files"]
        complete = manifest["complete"]
        if not isinstance(files, dict) or not isinstance(complete, bool):
            raise TypeError
    except (OSError, ValueError, KeyError, TypeError, RecursionError):
        return None
    return manifest


class OutputDir:
    """A run's output directory, written as one unit.

    Use it as a context manager. On entry it creates the directory, takes
    the lock and removes what dead runs left staged; files are written with
    :meth:`write` (or into :meth:`path`, then :meth:`add`) to the staging
    area; :meth:`commit` publishes them. Leaving the block without a
    commit (an exception, Ctrl-C) discards the staged files and leaves the
    directory's previous content, manifest included, as it was (a
    directory the run created is removed again if nothing is left in it).

    Args:
        directory: The output directory, created if missing, or the URL
            of a prefix in an object store (``s3://bucket/sweep``).
        command: What is writing, e.g. ``"ftc track"``, for the lock and
            the manifest.
        settings: JSON-ready settings recorded in the manifest.

    Raises:
        OutputError: If the directory is the empty path, or another live
            process holds its lock (naming its PID), or the lock file is
            a symbolic link or a hard link.
        SettingError: If the directory is a URL of a scheme that is not
            installed, or a path that is a URL with its ``//`` lost.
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
        self.store = open_store(directory)
        self.directory = (
            self.store.url if self.store.remote else self.store.directory
        )
        self.command = command
        self.settings = {} if settings is None else settings
        self._staged: dict[str, Path] = {}
        self._locked = False
        self._staging = None
        self._created = False
        self._committed = False

    def __enter__(self) -> OutputDir:
        """Create the directory, take the lock, prepare the staging area."""
        # A file in the way: mkdir's FileExistsError names it.
        self._created = self.store.ensure()
        self.store.lock(LOCK, self.command)
        self._locked = True
        try:
            self._staging = self.store.new_staging()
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
            self.store.remove_if_empty()

    def path(self, name: str) -> Path:
        """Return the staging path of output file ``name``.

        ``name`` may hold folders (``figures/map.png``), each a plain
        name.
        """
        from ._storage._names import check_name

        check_name(name)
        if name in (MANIFEST, LOCK) or name.startswith(_STAGING_PREFIX):
            raise OutputError(f"not an output file name: {name!r}")
        staged = self._staging / name
        staged.parent.mkdir(parents=True, exist_ok=True)
        return staged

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

    def commit(self, *, complete: bool = True, **extra):
        """Publish the staged files, then write the manifest.

        The commit is a critical step (:mod:`finite_time_ctrl._critical`):
        under ``ftc``, SIGINT and SIGTERM wait until it is done. The old
        manifest is first replaced by one marked incomplete, so an
        interrupt in a script of one's own, or even a hard kill, in the
        middle of the renames leaves a directory that says it is partial.
        Files an earlier run listed in its manifest and this run did not
        write are removed: the directory never mixes runs.

        Args:
            complete: Whether the run wrote everything it meant to.
            **extra: JSON-ready entries added to the manifest (e.g.
                ``missing``, ``note``).

        Returns:
            The manifest's path (or URL).
        """
        store = self.store
        with critical():
            previous = read_manifest(store) or {}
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
            store.write_bytes(MANIFEST, _dumps(manifest))
            for name, staged in self._staged.items():
                store.publish(name, staged)
            for name in previous.get("files") or {}:
                if name not in files:
                    try:
                        store.remove(name)
                    except (OSError, OutputError):
                        pass  # not a name inside the output: never ours
            store.sync()
            manifest["complete"] = bool(complete)
            store.write_bytes(MANIFEST, _dumps(manifest))
            self._committed = True
        if store.remote:
            return f"{self.directory}/{MANIFEST}"
        return store.path(MANIFEST)

    def _release(self) -> None:
        if self._locked:
            self.store.unlock()
            self._locked = False


def _sha256(path: Path) -> str:
    with open(path, "rb") as f:
        return _sha256_of(f)


def _sha256_of(f) -> str:
    h = hashlib.sha256()
    for block in iter(lambda: f.read(1 << 20), b""):
        h.update(block)
    return h.hexdigest()


def _dumps(obj) -> bytes:
    return (json.dumps(obj, indent=2, allow_nan=False) + "\n").encode()
