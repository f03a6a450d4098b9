"""Meshes of URDFs from anywhere, and who may widen where they are read.

Observed:

- a rollout whose settings named a URDF with a ``file://`` mesh outside
  its tree and ``plant_package_dirs=["/"]`` made ``ftc view r.npz --html``
  embed that outside file in the page: the rollout's own package dirs were
  searched, even with ``--robot``;
- a relative ``file://meshes/...`` was resolved against the working
  directory: the URDF loaded from its own folder and was refused from any
  other;
- a ``file:///opt/ros/...`` mesh missing on this machine refused the
  robot, although the dynamics never read a mesh;
- a package folder equal to the URDF's folder was printed twice.
"""

from __future__ import annotations

import os
import warnings

import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.exceptions import ModelError, ViewerWarning
from finite_time_ctrl.viewer import _scene
from tests.rollouts import zero_rollout
from tests.unit._urdf import _INERTIAL, arm_urdf
from tests.viewer_testing import swing

_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def _write(folder, filename, name="arm.urdf"):
    inertial = _INERTIAL.format(mass="1.0", ixx="0.02")
    visual = (
        f'<visual><geometry><mesh filename="{filename}"/></geometry></visual>'
    )
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(arm_urdf(upper_inertial=inertial + visual))
    return path


@pytest.fixture
def secret(tmp_path):
    (tmp_path / "secret").mkdir()
    path = tmp_path / "secret" / "box.obj"
    path.write_text(_OBJ + "# SECRET\n")
    return path


def _rollout_naming(urdf, **settings):
    r = zero_rollout(
        2,
        2,
        settings={
            "dt": 1.0,
            "plant": "arm",
            "plant_urdf": str(urdf),
            **settings,
        },
    )
    return r


@pytest.mark.parametrize("with_robot", [False, True])
def test_a_rollout_file_cannot_widen_where_meshes_are_read(
    tmp_path, secret, with_robot, capsys
):
    urdf = _write(tmp_path / "robot", f"file://{secret}")
    saved = _rollout_naming(urdf, plant_package_dirs=["/"]).save(
        tmp_path / "r.npz"
    )
    page = tmp_path / "page.html"
    argv = ["view", str(saved), "--html", str(page)]
    if with_robot:
        argv += ["--robot", str(urdf)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "outside" in err and "box.obj" in err
    assert not page.exists()


def test_the_users_own_package_dir_does_widen_them(tmp_path, secret):
    urdf = _write(tmp_path / "robot", f"file://{secret}")
    robot = ftc.load_robot(urdf, package_dirs=[secret.parent])
    [obj] = _scene.visual_model(robot).geometryObjects
    assert os.path.samefile(obj.meshPath, secret)


def test_a_relative_file_uri_is_resolved_against_the_urdfs_folder(
    tmp_path, monkeypatch
):
    folder = tmp_path / "robot"
    (folder / "meshes").mkdir(parents=True)
    (folder / "meshes" / "box.obj").write_text(_OBJ)
    urdf = _write(folder, "file://meshes/box.obj")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    robot = ftc.load_robot(os.path.relpath(urdf))
    [obj] = _scene.visual_model(robot).geometryObjects
    assert os.path.samefile(obj.meshPath, folder / "meshes" / "box.obj")


def test_a_missing_mesh_loads_and_the_viewer_says_once_what_it_cannot_draw(
    tmp_path,
):
    missing = "file:///opt/ros/noetic/share/arm_description/meshes/up.stl"
    urdf = _write(tmp_path / "robot", missing)
    robot = ftc.load_robot(urdf)  # strict: the dynamics do not need it
    assert robot.nv == 2
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        page = ftc.viewer.export_html(robot, swing(robot), tmp_path / "p.html")
    shown = [w for w in caught if issubclass(w.category, ViewerWarning)]
    assert len(shown) == 1, [str(w.message) for w in caught]
    message = str(shown[0].message)
    assert str(urdf) in message
    assert "1 visual mesh(es) not found, not drawn: link 'upper'" in message
    assert missing in message and "--package-dir" in message
    assert page.is_file()


def test_a_folder_given_twice_is_named_once(tmp_path, secret):
    folder = tmp_path / "robot"
    urdf = _write(folder, f"file://{secret}")
    with pytest.raises(ModelError) as info:
        ftc.load_robot(urdf, package_dirs=[folder])
    message = str(info.value)
    assert message.count(str(folder)) == 2  # the URDF's path, the tree
    assert f"outside {folder};" in message
