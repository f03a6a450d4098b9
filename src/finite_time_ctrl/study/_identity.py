"""What a study's members depend on, by content: files, recipe, versions.

The fingerprint of a study (:meth:`Study.fingerprint`), the workers' robot
cache and the resume check all key on a :class:`RobotSource`'s digest,
never on a path: edit a link's mass in a URDF and the digest changes, so
a worker builds the robot again and ``--resume`` refuses to mix old and
new members.

- A robot given by **name or URDF path** (a ``functools.partial`` of
  :func:`~finite_time_ctrl.load_robot`) is identified by its recipe (the
  name or path, the options) and the bytes of its files
  (:func:`~finite_time_ctrl.model_files.model_files`: the URDF and the
  meshes it names). A URDF given by path can also carry those bytes
  (``with_files=True``, for workers without the client's file system).
- A robot built by **a function** of the user's is identified by the
  function's module, name and source code (its pickled bytes if the
  source cannot be read). What the function reads is not seen: give the
  URDF to the study by path to have it covered.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import json
import os
import sys
import uuid
from dataclasses import dataclass, field
from pathlib import Path

#: Distributions whose versions a study's numbers depend on.
VERSIONED = ("pin", "numpy", "example-robot-data", "cloudpickle")


def library_versions() -> dict:
    """Return the versions of Python, this library and what it computes with.

    Read from the installed distributions' metadata: nothing is imported.
    """
    from importlib import metadata

    from .._version import __version__

    out = {
        "python": "{}.{}".format(*sys.version_info[:2]),
        "finite_time_ctrl": __version__,
    }
    for name in VERSIONED:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def version_mismatch(client: dict, found: dict, where: str) -> str | None:
    """Return why ``found`` (a worker's versions) differs from ``client``.

    ``None`` if they agree; else one line naming ``where`` and each
    version that differs, with the fix.
    """
    differ = [
        f"{name} {found.get(name)} (the client: {ours})"
        for name, ours in sorted(client.items())
        if found.get(name) != ours
    ]
    if not differ:
        return None
    return (
        f"{where} runs {', '.join(differ)}; install the client's versions "
        "on every worker (pip install "
        f"finite_time_ctrl=={client.get('finite_time_ctrl')} and the "
        "same Pinocchio, NumPy and example-robot-data)"
    )


@dataclass(frozen=True)
class RobotSource:
    """How to build a study's nominal robot, and what it is made of.

    Attributes:
        recipe: The callable that builds the Robot.
        digest: Hex SHA-256 of the recipe and the content of its files.
        target: For a URDF recipe, the name or path it was given; else
            ``None``.
        paths: The client's paths of the files (the URDF first).
        search: The client's mesh search directories.
        files_digest: Hex SHA-256 of the files' bytes, in order.
        by_path: Whether the URDF was given by path (not by a name).
        run: A token of the run the source was made for.
        files: With ``with_files``, the bytes of each of ``paths``.
    """

    recipe: object
    digest: str
    target: str | None = None
    paths: tuple = ()
    search: tuple = ()
    files_digest: str | None = None
    by_path: bool = False
    files: tuple | None = field(default=None, repr=False)
    run: str = field(default_factory=lambda: uuid.uuid4().hex)

    @property
    def cache_key(self) -> str:
        """What the workers' caches key on: the digest.

        For a function recipe (whose reads are not seen) the run too: it
        is built again in every run.
        """
        return self.digest if self.target else f"{self.digest}-{self.run}"


def robot_source(recipe, *, with_files: bool = False) -> RobotSource:
    """Return the :class:`RobotSource` of a study's robot recipe.

    Args:
        recipe: The study's :attr:`~finite_time_ctrl.study.Study.recipe`.
        with_files: Carry the bytes of a URDF given by path and of its
            meshes (for workers without the client's file system).

    Raises:
        RobotNotFoundError: If the name or the URDF does not resolve.
        ModelError: If the URDF is malformed, names a mesh outside its
            trees, or its files exceed
            :data:`~finite_time_ctrl.model_files.MAX_BYTES`.
    """
    target = _load_robot_target(recipe)
    if target is None:
        return RobotSource(recipe, callable_digest(recipe))
    from ..model_files import model_files
    from ..stage import plain

    urdf, search = resolve_urdf(target, recipe.keywords.get("package_dirs"))
    by_path = urdf == Path(target).expanduser()

    paths = model_files(urdf, search)
    contents = [p.read_bytes() for p in paths]
    files_digest = contents_digest(contents)
    described = json.dumps(
        {
            "recipe": "finite_time_ctrl.load_robot",
            "target": target,
            "options": plain(
                {
                    k: v
                    for k, v in recipe.keywords.items()
                    if k != "package_dirs"
                }
            ),
            "files": files_digest,
        },
        sort_keys=True,
    )
    return RobotSource(
        recipe,
        hashlib.sha256(described.encode()).hexdigest(),
        target=target,
        paths=tuple(os.path.abspath(p) for p in paths),
        search=tuple(os.path.abspath(d) for d in search),
        files_digest=files_digest,
        by_path=by_path,
        files=tuple(contents) if with_files and by_path else None,
    )


def resolve_urdf(target: str, package_dirs=None) -> tuple[Path, tuple]:
    """Return ``(urdf, search_dirs)`` of a robot name or URDF path.

    The same rule as :func:`~finite_time_ctrl.load_robot`: a path (it ends
    in ``.urdf``, holds a separator, or is a file) is a URDF; anything
    else is a name of :func:`~finite_time_ctrl.robot_names.find_robot`.

    Raises:
        RobotNotFoundError: If the file does not exist or the name is not
            known (with the close matches).
    """
    from .._packages import search_dirs
    from ..loading import resolve_robot

    urdf, _, dirs, _ = resolve_robot(target)
    return Path(urdf), tuple(
        str(d) for d in (*dirs, *search_dirs(package_dirs or ()))
    )


def contents_digest(contents) -> str:
    """Return the hex SHA-256 of files' bytes, in order (not their paths)."""
    h = hashlib.sha256()
    for data in contents:
        h.update(hashlib.sha256(data).digest())
    return h.hexdigest()


def _load_robot_target(recipe) -> str | None:
    """Return the name or path of a ``partial(load_robot, x)``, else None."""
    from ..loading import load_robot

    if (
        isinstance(recipe, functools.partial)
        and recipe.func is load_robot
        and len(recipe.args) == 1
        and isinstance(recipe.args[0], (str, os.PathLike))
    ):
        return os.fspath(recipe.args[0])
    return None


def callable_digest(fn) -> str:
    """Return the hex SHA-256 of a function's module, name and code.

    For a ``functools.partial``, of its function's and its arguments'.
    """
    return hashlib.sha256(_callable_identity(fn)).hexdigest()


def _callable_identity(recipe) -> bytes:
    """Return what identifies a function: its name and its code."""
    func, extra = recipe, ""
    if isinstance(recipe, functools.partial):
        func = recipe.func
        extra = repr((recipe.args, sorted(recipe.keywords.items())))
    module = getattr(func, "__module__", "?")
    name = f"{module}.{getattr(func, '__qualname__', '?')}"
    try:
        code = inspect.getsource(func)
    except (OSError, TypeError):
        import cloudpickle

        code = cloudpickle.dumps(func).hex()
    return f"{name}\n{extra}\n{code}".encode()
