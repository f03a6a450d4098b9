"""URDFs no one here wrote: harmless defects load, real ones are refused.

Observed: a vendor file whose base link has mass 0 and a non-zero
inertia (welded to the world, so the inertia never enters the dynamics)
loads with a warning; the same defect on a moving link is refused with a
message naming the override; a kinematics-only file is refused with
advice; a package installed under another name can be mapped.
"""

from __future__ import annotations

import os

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.exceptions import ModelError, ModelWarning, SettingError

from ._urdf import arm_urdf, write

# A link with mass 0 and a non-zero inertia, as the iiwa's base link.
_MASSLESS = (
    '<link name="{name}"><inertial><mass value="0"/>'
    '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>'
    "</inertial></link>"
    '<joint name="{name}_weld" type="fixed">'
    '<parent link="{parent}"/><child link="{name}"/></joint>'
)


def _massless_on(parent: str, name="pedestal") -> str:
    return arm_urdf(extra=_MASSLESS.format(name=name, parent=parent))


def test_welded_link_defect_warns_and_leaves_the_dynamics_unchanged(
    tmp_path,
):
    path = write(tmp_path, _massless_on("base"))
    with pytest.warns(ModelWarning, match="welded to the world"):
        robot = ftc.load_robot(path)  # strict, the default
    clean = ftc.load_robot(write(tmp_path, arm_urdf(), "clean.urdf"))
    q = np.array([0.3, -0.7])
    # The welded inertia is merged into the fixed base, which no term of
    # Eq. (1) reads: M(q) and g(q) are the clean file's, bit for bit up to
    # the order of Pinocchio's sums (1e-15 relative).
    np.testing.assert_allclose(
        robot.mass_matrix(q), clean.mass_matrix(q), rtol=1e-14, atol=0
    )
    np.testing.assert_allclose(
        robot.gravity(q), clean.gravity(q), rtol=1e-14, atol=1e-14
    )


def test_welded_chain_of_fixed_joints_is_welded_too(tmp_path):
    extra = _MASSLESS.format(name="plate", parent="base") + (
        _MASSLESS.format(name="flange", parent="plate")
    )
    path = write(tmp_path, arm_urdf(extra=extra))
    with pytest.warns(ModelWarning, match="welded") as caught:
        ftc.load_robot(path)
    warned = " ".join(str(w.message) for w in caught)
    assert "'plate'" in warned and "'flange'" in warned


def test_same_defect_on_a_moving_link_is_refused_naming_the_override(
    tmp_path,
):
    # Fixed to the forearm: the elbow moves it, its inertia is in M(q).
    path = write(tmp_path, _massless_on("fore", name="tool"))
    with pytest.raises(ModelError, match="'tool' has mass 0") as err:
        ftc.load_robot(path)
    message = str(err.value)
    assert "strict=False" in message and "--lenient" in message
    assert "unphysical" in message  # what overriding risks
    with pytest.warns(ModelWarning, match="accepted because strict=False"):
        ftc.load_robot(path, strict=False)


def test_triangle_inequality_refusal_names_the_override(tmp_path):
    path = write(tmp_path, arm_urdf(ixx="0.1"))  # 0.02 + 0.02 < 0.1
    with pytest.raises(ModelError, match="triangle inequality.*--lenient"):
        ftc.load_robot(path)


def test_kinematics_only_urdf_is_refused_with_advice(tmp_path):
    path = write(tmp_path, arm_urdf(upper_inertial="", fore_inertial=""))
    for strict in (True, False):
        with pytest.raises(ModelError, match="no link has an <inertial>"):
            ftc.load_robot(path, strict=strict)
    with pytest.raises(ModelError, match="data sheet.*CAD.*identification"):
        ftc.load_robot(path)


# --- package directories --------------------------------------------------
_OBJ = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n"


def _with_mesh(uri: str) -> str:
    visual = f'<visual><geometry><mesh filename="{uri}"/></geometry></visual>'
    link = '<link name="upper">'
    return arm_urdf().replace(link, link + visual, 1)


def _renamed_package(tmp_path):
    """A package ``kr16_support`` installed in a folder ``kuka_kr16``."""
    folder = tmp_path / "install" / "kuka_kr16"
    (folder / "meshes").mkdir(parents=True)
    (folder / "meshes" / "link.obj").write_text(_OBJ)
    urdf = write(
        tmp_path, _with_mesh("package://kr16_support/meshes/link.obj")
    )
    return urdf, folder


def _mesh_files(robot):
    geom = pin.buildGeomFromUrdf(
        robot.model,
        str(robot.urdf_path),
        pin.GeometryType.VISUAL,
        package_dirs=list(robot.package_dirs),
    )
    return [obj.meshPath for obj in geom.geometryObjects]


def test_a_renamed_package_maps_by_name(tmp_path):
    urdf, folder = _renamed_package(tmp_path)
    robot = ftc.load_robot(urdf, package_dirs={"kr16_support": folder})
    (mesh,) = _mesh_files(robot)
    assert os.path.realpath(mesh) == str(folder / "meshes" / "link.obj")


def test_without_the_mapping_the_mesh_is_not_found(tmp_path):
    # The control case: the folder's parent as a search directory does not
    # hold a folder named like the package, so Pinocchio cannot find it.
    urdf, folder = _renamed_package(tmp_path)
    robot = ftc.load_robot(urdf, package_dirs=[folder.parent])
    with pytest.raises((ValueError, RuntimeError, OSError)):
        _mesh_files(robot)


def test_a_mapped_package_still_cannot_escape_its_folder(tmp_path):
    urdf, folder = _renamed_package(tmp_path)
    (tmp_path / "install" / "secret.obj").write_text(_OBJ)
    escape = write(
        tmp_path,
        _with_mesh("package://kr16_support/../secret.obj"),
        "escape.urdf",
    )
    with pytest.raises(ModelError, match="outside"):
        ftc.load_robot(escape, package_dirs={"kr16_support": folder})
    assert urdf.is_file()


@pytest.mark.parametrize(
    "mapping, pattern",
    [
        ({"a/b": "."}, "package name"),
        ({"..": "."}, "package name"),
        ({"pkg": "/nonexistent/folder"}, "'pkg' must be an existing"),
    ],
)
def test_bad_mappings_are_refused_naming_the_package(
    tmp_path, mapping, pattern
):
    urdf = write(tmp_path, arm_urdf())
    with pytest.raises(SettingError, match=pattern):
        ftc.load_robot(urdf, package_dirs=mapping)


# --- the command line -----------------------------------------------------
def _track(urdf, out, *extra):
    argv = ["track", str(urdf), "--t-final", "0.01", "--no-figures"]
    return main([*argv, "--out", str(out), *extra])


def test_cli_lenient_loads_what_strict_refuses(tmp_path, capsys):
    urdf = write(tmp_path, _massless_on("fore", name="tool"))
    assert _track(urdf, tmp_path / "a") == 2
    err = capsys.readouterr().err
    assert "error:" in err and "--lenient" in err and "Traceback" not in err
    assert _track(urdf, tmp_path / "b", "--lenient") == 0
    err = capsys.readouterr().err
    assert "warning:" in err and "accepted because strict=False" in err


def test_cli_maps_a_renamed_package(tmp_path, capsys):
    urdf, folder = _renamed_package(tmp_path)
    arg = f"kr16_support={folder}"
    assert _track(urdf, tmp_path / "out", "--package-dir", arg) == 0
    assert "error" not in capsys.readouterr().err


def test_cli_reports_a_bad_mapping_without_a_traceback(tmp_path, capsys):
    urdf = write(tmp_path, arm_urdf())
    status = _track(urdf, tmp_path / "o", "--package-dir", "pkg=/no/such")
    assert status == 2
    err = capsys.readouterr().err
    assert "'pkg' must be an existing directory" in err
