"""Mesh paths stay inside their package or the URDF's tree.

A URDF's ``<mesh filename>`` is read by Pinocchio and embedded in exported
pages; after resolving ``..`` and symbolic links it must lie inside the
package directory it was found in (``package://``), or inside the URDF's
own directory and the given package directories (``file://``, absolute and
relative paths). Otherwise the URDF is refused, naming the link and path.
"""

from __future__ import annotations

import os

import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.exceptions import ModelError
from finite_time_ctrl.viewer import _scene, export_html
from tests.unit._urdf import _INERTIAL, arm_urdf
from tests.viewer_testing import swing

_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


@pytest.fixture
def tree(tmp_path):
    """The package directory ws/ holds pkg/ and other/; secret/ is beside.

    ws/pkg/urdf/arm.urdf is the robot, ws/pkg/meshes/box.obj its mesh.
    """
    ws = tmp_path / "ws"
    for d in ("pkg/urdf", "pkg/meshes", "other"):
        (ws / d).mkdir(parents=True)
    (tmp_path / "secret").mkdir()
    (ws / "pkg/meshes/box.obj").write_text(_OBJ)
    (ws / "pkg/urdf/box.obj").write_text(_OBJ)
    (ws / "other/box.obj").write_text(_OBJ)
    (tmp_path / "secret/box.obj").write_text(_OBJ + "# SECRET\n")
    return ws


def _urdf(tree, filename):
    inertial = _INERTIAL.format(mass="1.0", ixx="0.02")
    visual = (
        f'<visual><geometry><mesh filename="{filename}"/></geometry></visual>'
    )
    path = tree / "pkg/urdf/arm.urdf"
    path.write_text(arm_urdf(upper_inertial=inertial + visual))
    return path


ESCAPES = [
    "package://pkg/../other/box.obj",  # another package
    "package://pkg/meshes/../../../secret/box.obj",
    "package://../secret/box.obj",
    "file://{root}/../secret/box.obj",
    "{root}/../secret/box.obj",
    "../secret/box.obj",  # relative: resolved against ws/
]


@pytest.mark.parametrize("filename", ESCAPES)
def test_a_mesh_outside_its_tree_is_refused(tree, filename):
    filename = filename.format(root=tree)
    path = _urdf(tree, filename)
    with pytest.raises(ModelError) as info:
        ftc.load_robot(path, package_dirs=[tree])
    message = str(info.value)
    assert "\n" not in message
    assert "link 'upper'" in message
    assert repr(filename) in message
    assert "outside" in message


def test_a_symlink_out_of_the_package_is_refused(tree):
    os.symlink(tree.parent / "secret/box.obj", tree / "pkg/meshes/link.obj")
    path = _urdf(tree, "package://pkg/meshes/link.obj")
    with pytest.raises(ModelError, match=r"link 'upper'.*secret"):
        ftc.load_robot(path, package_dirs=[tree])


@pytest.mark.parametrize(
    "filename",
    [
        "package://pkg/meshes/box.obj",
        "package://pkg/urdf/../meshes/box.obj",
        "file://{root}/pkg/urdf/box.obj",
        "{root}/pkg/meshes/box.obj",
        "pkg/meshes/box.obj",
    ],
)
def test_a_mesh_inside_its_tree_loads_and_draws(tree, filename):
    path = _urdf(tree, filename.format(root=tree))
    robot = ftc.load_robot(path, package_dirs=[tree])
    gm = _scene.visual_model(robot)
    [obj] = gm.geometryObjects
    assert os.path.realpath(obj.meshPath).startswith(str(tree / "pkg"))


def test_the_viewer_refuses_a_robot_built_directly(tree, tmp_path):
    # Robot(...) bypasses load_robot: the viewer checks before Pinocchio
    # reads the mesh, and no page embeds the secret file.
    path = _urdf(tree, "package://pkg/../../secret/box.obj")
    robot = ftc.Robot(
        pin.buildModelFromUrdf(str(path)),
        name="arm",
        urdf_path=path,
        package_dirs=[str(tree)],
    )
    out = tmp_path / "page.html"
    with pytest.raises(ModelError, match="link 'upper'"):
        export_html(robot, swing(robot), out)
    assert not out.exists()
