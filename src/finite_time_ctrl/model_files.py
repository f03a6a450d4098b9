"""The files a robot's model is built from: its URDF and the meshes it names.

A study is identified by the content of what its members depend on
(:meth:`~finite_time_ctrl.study.Study.fingerprint`), and a URDF given by
path ships to the workers with these files, so that a worker needs no
shared file system. :func:`model_files` lists them: the URDF, then every
``<mesh filename>`` of a ``<visual>`` or ``<collision>`` that resolves to
an existing file, found the way Pinocchio finds it
(:mod:`finite_time_ctrl.validation.meshes`: package directories, then
``ROS_PACKAGE_PATH`` and ``AMENT_PREFIX_PATH``), each file once. A mesh
that does not resolve is left out, as Pinocchio leaves it to the viewer.
The dynamics read only the URDF; the meshes are listed because a robot's
description is all of them (and the viewer draws them).
"""

from __future__ import annotations

import os
from pathlib import Path

from .exceptions import ModelError

#: Most bytes :func:`model_files` accepts for a robot's files together.
MAX_BYTES = 64 * 2**20


def model_files(urdf, package_dirs=(), *, max_bytes: int = MAX_BYTES):
    """Return the files of a robot's description, the URDF first.

    Args:
        urdf: The URDF file.
        package_dirs: Search directories for ``package://`` and relative
            mesh names (as given to Pinocchio; a mapping is resolved by
            :func:`finite_time_ctrl._packages.search_dirs`).
        max_bytes: Most bytes of all the files together.

    Returns:
        A tuple of paths: the URDF, then the meshes in the order named,
        each as found in its search directory (not resolved through
        symbolic links, so that the layout can be rebuilt elsewhere).

    Raises:
        RobotNotFoundError: If the URDF does not exist.
        ModelError: If the URDF is malformed, a mesh resolves outside the
            trees it may be read from
            (:func:`~finite_time_ctrl.validation.check_mesh_paths`), or the
            files together exceed ``max_bytes`` (the message names the
            largest and says how to leave the meshes out).
    """
    from ._packages import search_dirs
    from .exceptions import RobotNotFoundError
    from .validation import check_mesh_paths, parse_urdf_xml

    urdf = Path(urdf)
    if not urdf.is_file():
        raise RobotNotFoundError(f"URDF file not found: {urdf}")
    dirs = search_dirs(package_dirs)
    root = parse_urdf_xml(urdf)
    files = [urdf]
    # The meshes as loading reads them: one rule (check_mesh_paths refuses
    # a mesh outside its tree and returns them all, resolved).
    for mesh in check_mesh_paths(urdf, dirs, root):
        if mesh.file is not None and mesh.file.is_file():
            if mesh.file not in files:
                files.append(mesh.file)
    sizes = {f: os.stat(f).st_size for f in files}
    total = sum(sizes.values())
    if total > max_bytes:
        largest = sorted(files, key=sizes.get, reverse=True)[:3]
        listed = ", ".join(f"{f} ({sizes[f]} bytes)" for f in largest)
        raise ModelError(
            f"{urdf}: the URDF and its {len(files) - 1} mesh files are "
            f"{total} bytes, more than max_bytes={max_bytes}; the largest: "
            f"{listed}. The dynamics need no mesh: give a copy of the URDF "
            "without its <visual> and <collision> elements"
        )
    return tuple(files)
