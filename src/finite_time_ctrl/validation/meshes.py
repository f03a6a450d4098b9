"""Where a URDF's meshes are, and the trees they may be read from.

The dynamics never read a mesh: only the viewer does, and an exported
page embeds each mesh's bytes. So a URDF naming
``package://pkg/../../secret.obj`` or ``file:///home/me/.ssh/key`` must
not make the viewer read that file, while a mesh that simply is not on
this machine (``file:///opt/ros/...`` in a URDF dumped from a ROS
install) is no reason to refuse the robot.

:func:`resolve_meshes` resolves every ``<mesh filename>`` once, following
``..`` and symbolic links:

- ``package://pkg/...`` and ``model://pkg/...``: in the search
  directories, and must lie inside the package directory ``<dir>/pkg`` it
  was found in;
- a relative path, and a relative ``file://`` path: against the URDF's own
  folder first (as the file was written next to its meshes), where it
  must lie inside that folder or a package directory the caller gave,
  then in the search directories, where it must lie inside the one it
  was found in;
- an absolute path or ``file://`` path: must lie inside the URDF's folder
  or one of the package directories the caller gave.

The search directories are the package directories, then those of
``ROS_PACKAGE_PATH`` and ``AMENT_PREFIX_PATH`` (``<prefix>/share``), as in
Pinocchio. A mesh that is found outside its tree is refused
(:func:`check_mesh_paths`); one that is not found (or has a scheme such
as ``http://``) is *missing*: never read, left out of the drawing, and
reported by the viewer. Only the caller's arguments widen the trees,
never a file's contents.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from ..exceptions import ModelError

_PACKAGE_SCHEMES = ("package", "model")


@dataclass(frozen=True)
class Mesh:
    """One ``<mesh filename>`` of a URDF, resolved.

    Attributes:
        link: The link whose ``<visual>`` or ``<collision>`` it is in.
        filename: The text of the attribute.
        element: The ``<mesh>`` element (to rewrite or drop it).
        file: The file it names, or None if none was found (missing).
        roots: The trees ``file`` must lie in.
    """

    link: str
    filename: str
    element: ET.Element
    file: Path | None
    roots: tuple[Path, ...]

    @property
    def missing(self) -> bool:
        """Whether no file was found for it."""
        return self.file is None

    @property
    def outside(self) -> bool:
        """Whether the file found lies outside every tree it may be in."""
        return self.file is not None and not _inside(self.file, self.roots)


def _ros_paths() -> list[str]:
    dirs = []
    for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if entry:
            dirs.append(entry)
    for entry in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if entry:
            dirs.append(os.path.join(entry, "share"))
    return dirs


def _inside(path: Path, roots) -> bool:
    real = Path(os.path.realpath(path))
    for root in roots:
        root = Path(os.path.realpath(root))
        if real == root or root in real.parents:
            return True
    return False


def _unique(paths) -> tuple[Path, ...]:
    """The paths in order, each once (after resolving links)."""
    seen, out = set(), []
    for p in paths:
        key = os.path.realpath(p)
        if key not in seen:
            seen.add(key)
            out.append(Path(p))
    return tuple(out)


def mesh_search_dirs(package_dirs) -> list[str]:
    """Return the directories Pinocchio searches for meshes, in order.

    Args:
        package_dirs: The package directories given to the loader.
    """
    return [str(d) for d in package_dirs] + _ros_paths()


def _locate(filename: str, folder: Path, search, allowed):
    """Return ``(file or None, roots)`` for one filename."""
    scheme, sep, rest = filename.partition("://")
    if sep and scheme in _PACKAGE_SCHEMES:
        package = rest.lstrip("/").split("/", 1)[0]
        if package in ("", ".", ".."):
            # Not a package URI but a way out of one: refused, found or not.
            return Path(rest), ()
        for d in search:
            candidate = Path(d + "/" + rest)
            if candidate.exists():
                return candidate, (Path(d) / package,)
        return None, ()
    if sep and scheme != "file":
        return None, ()  # http:// and the like: never fetched
    name = rest if sep else filename
    if os.path.isabs(name):
        return (Path(name) if Path(name).exists() else None), allowed
    candidate = folder / name
    if candidate.exists():
        return candidate, allowed
    for d in search:
        candidate = Path(d + "/" + name)
        if candidate.exists():
            return candidate, (Path(d),)
    return None, ()


def resolve_meshes(path, package_dirs=(), root: ET.Element | None = None):
    """Return every ``<mesh>`` of a URDF's links, resolved.

    Args:
        path: The URDF file.
        package_dirs: The directories the caller gave for ``package://``
            and relative meshes.
        root: The URDF's parsed ``<robot>`` element, if already parsed.

    Returns:
        A list of :class:`Mesh`, in document order.
    """
    path = Path(path)
    if root is None:
        from .urdf import parse_urdf_xml

        root = parse_urdf_xml(path)
    folder = path.resolve().parent
    search = mesh_search_dirs(package_dirs)
    allowed = _unique([folder, *(Path(d) for d in package_dirs)])
    out = []
    for link in root.iter("link"):
        for mesh in link.iter("mesh"):
            filename = mesh.get("filename")
            if not filename:
                continue
            file, roots = _locate(filename, folder, search, allowed)
            out.append(
                Mesh(link.get("name"), filename, mesh, file, _unique(roots))
            )
    return out


def check_mesh_paths(path, package_dirs=(), root: ET.Element | None = None):
    """Refuse a URDF whose meshes lie outside the trees allowed them.

    A mesh that is not found is not an error here (the dynamics never
    read it); the viewer leaves it out and says so.

    Args:
        path: The URDF file, as the user named it (for messages).
        package_dirs: Directories searched for ``package://`` and relative
            meshes.
        root: The URDF's parsed ``<robot>`` element, if already parsed.

    Returns:
        The resolved meshes (:func:`resolve_meshes`).

    Raises:
        ModelError: If a ``<mesh filename>`` of a ``<visual>`` or
            ``<collision>`` resolves, after ``..`` and symbolic links, to
            an existing file outside the tree it may be read from; the
            message names the file, the link, the filename, where it leads
            and how to allow it.
    """
    meshes = resolve_meshes(path, package_dirs, root)
    for mesh in meshes:
        if not mesh.outside:
            continue
        where = (
            ", ".join(str(r) for r in mesh.roots)
            or "no package directory (the package name is empty or '..')"
        )
        raise ModelError(
            f"{path}: link {mesh.link!r}: mesh {mesh.filename!r} resolves "
            f"to {os.path.realpath(mesh.file)}, outside {where}; a mesh "
            f"must stay inside the package directory it is found in "
            f"(package://), or inside the URDF's directory and the "
            f"package_dirs (file://, absolute and relative paths): to allow "
            f"that tree, give its root as a package directory (ftc: "
            f"--package-dir)"
        )
    return meshes


def check_geometry_paths(path, package_dirs, geometry_model) -> None:
    """Check where Pinocchio actually found each mesh of a geometry model.

    A second line of defence behind :func:`check_mesh_paths`: every mesh
    file of ``geometry_model`` lies in the URDF's directory, a package
    directory or a search directory.

    Args:
        path: The URDF file.
        package_dirs: The package directories given to Pinocchio.
        geometry_model: ``pin.GeometryModel`` built from ``path``.

    Raises:
        ModelError: If a mesh file lies elsewhere.
    """
    path = Path(path)
    roots = [path.resolve().parent, *mesh_search_dirs(package_dirs)]
    for obj in geometry_model.geometryObjects:
        mesh = obj.meshPath
        if mesh and os.path.exists(mesh) and not _inside(Path(mesh), roots):
            raise ModelError(
                f"{path}: geometry {obj.name!r} was read from "
                f"{os.path.realpath(mesh)}, outside the URDF's directory "
                f"and the package directories"
            )
