"""Package directories: folders to search, or a ``{package: folder}`` map.

Pinocchio (like ROS) resolves ``package://pkg/path`` as ``<dir>/pkg/path``
for each search directory ``<dir>``: a package installed under another
name (``package://kuka_kr16_support/...`` in a folder ``kuka_kr16/``)
cannot be found. A mapping ``{"kuka_kr16_support": "/opt/kuka_kr16"}`` is
turned into a search directory holding one symbolic link per package,
``<staging>/kuka_kr16_support -> /opt/kuka_kr16``, created once per
process and removed at exit. Pinocchio, the viewer and the mesh-path
checks (which follow symbolic links) then see an ordinary package
directory, and a mesh still cannot leave the folder it is mapped to.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path

from .exceptions import SettingError

#: Staging directories made by this process, by mapping.
_STAGED: dict[tuple, str] = {}


def search_dirs(package_dirs) -> tuple[str, ...]:
    """Return the search directories of ``package_dirs``.

    Args:
        package_dirs: Folders searched for ``package://`` URIs (each
            holds a folder per package), a mapping ``{package_name:
            folder}`` (the folder is the package's own), or a sequence
            mixing both.

    Returns:
        Directories, in order, a mapping becoming one staging directory.

    Raises:
        SettingError: If a package name is empty, ``.``, ``..`` or holds a
            path separator, or a mapped folder is not a directory.
    """
    if isinstance(package_dirs, (Mapping, str, os.PathLike)):
        package_dirs = [package_dirs]
    if isinstance(package_dirs, bytes) or not isinstance(
        package_dirs, Iterable
    ):
        raise SettingError(
            f"package_dirs must be a folder, a mapping {{package: folder}} "
            f"or a sequence of them; got {type(package_dirs).__name__} "
            f"{package_dirs!r}"
        )
    out = []
    for item in package_dirs:
        if isinstance(item, Mapping):
            out.append(_staged(item))
        elif isinstance(item, (str, os.PathLike)):
            out.append(os.fspath(item))
        else:
            raise SettingError(
                f"package_dirs: each entry is a folder or a mapping "
                f"{{package: folder}}; got {type(item).__name__} {item!r}"
            )
    return tuple(out)


def parse_package_option(text: str):
    """Return ``--package-dir`` text as a folder or a one-entry mapping.

    ``NAME=FOLDER`` maps a package name to its folder; anything else, or
    text that is itself an existing directory, is a folder to search.

    Args:
        text: The option's value.
    """
    name, sep, folder = text.partition("=")
    if sep and name and "/" not in name and not os.path.isdir(text):
        return {name: folder}
    return text


def _staged(mapping: Mapping) -> str:
    checked = []
    for name, folder in mapping.items():
        name = str(name)
        if name in ("", ".", "..") or "/" in name or os.sep in name:
            raise SettingError(
                f"package_dirs: a package name must be a non-empty name "
                f"without path separators, not '.' or '..'; got {name!r}"
            )
        folder = Path(folder).expanduser()
        if not folder.is_dir():
            raise SettingError(
                f"package_dirs: the folder of package {name!r} must be an "
                f"existing directory; got {str(folder)!r}"
            )
        checked.append((name, str(folder.resolve())))
    key = tuple(sorted(checked))
    staged = _STAGED.get(key)
    if staged is None or not os.path.isdir(staged):
        staged = tempfile.mkdtemp(prefix="ftc-packages-")
        if not _STAGED:
            atexit.register(_remove_staged)
        for name, folder in key:
            os.symlink(folder, os.path.join(staged, name))
        _STAGED[key] = staged
    return staged


def _remove_staged() -> None:
    for staged in _STAGED.values():
        shutil.rmtree(staged, ignore_errors=True)
