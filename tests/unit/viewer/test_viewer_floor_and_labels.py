"""The scene's floor grid and the name tags of side-by-side robots.

The floor sits at the robot's lowest point over the frames shown (its
base, when nothing reaches below it), checked against yourdfpy's meshes
and primitives posed by its own forward kinematics; each robot of a
side-by-side page carries its own label, above it.
"""

from __future__ import annotations

import base64
import functools

import numpy as np
import pytest
import yourdfpy

from finite_time_ctrl import viewer
from finite_time_ctrl.viewer import _captions, _scene, frame_indices
from finite_time_ctrl.viewer._layout import grid_cell
from tests.rollouts import replay_rollout
from tests.unit.viewer.test_viewer_html import decode_page
from tests.viewer_testing import EXAMPLE_ROBOTS, PANDA_URDF, panda


def _properties(cmds, path):
    return {
        c["property"]: c["value"]
        for c in cmds
        if c["type"] == "set_property" and c["path"] == path
    }


def _root(cmds, label):
    """Where the page draws ``label``'s robot base, shape (3,)."""
    for c in cmds:
        if c["type"] == "set_transform" and c["path"] == f"/meshcat/{label}":
            return np.array(c["matrix"]).reshape(4, 4).T[:3, 3]
    raise AssertionError(f"no transform of {label}")


def _yourdfpy_lowest(urdf, qs, **load):
    """The lowest z of the robot's visuals over ``qs``, by yourdfpy."""
    model = yourdfpy.URDF.load(str(urdf), **load)
    n = len(model.actuated_joint_names)
    low = np.inf
    for q in qs:
        model.update_cfg(np.asarray(q)[:n])
        low = min(low, float(model.scene.bounds[0][2]))
    return low


def _floor(path, label):
    """The page's floor height in the robot's own coordinates."""
    _, cmds, _ = decode_page(path)
    grid = _properties(cmds, "/Grid")
    return grid["position"][2] - _root(cmds, label)[2], grid, cmds


def test_the_floor_is_the_lowest_point_of_a_hanging_arm(
    arm, fidc_rollout, tmp_path
):
    """The paper's arm hangs from its base: the floor is 2 m below it."""
    path = viewer.export_html(arm, fidc_rollout, tmp_path / "p.html")
    floor, _, _ = _floor(path, "FIDC")
    idx = frame_indices(fidc_rollout.t, 30.0)
    qs = np.vstack([fidc_rollout.q[idx], fidc_rollout.q_d[idx]])
    # yourdfpy tessellates the rotor's cylinder: 1 mm of slack.
    assert floor == pytest.approx(
        _yourdfpy_lowest(arm.urdf_path, qs), abs=1e-3
    )
    assert floor < -1.5


def _panda_reaching_down(robot):
    """The Panda turning and leaning forward, elbow bent: below its base."""
    n = 31
    t = np.linspace(0.0, 1.0, n)
    q = np.tile(robot.neutral(), (n, 1))
    q[:, 0] = 0.8 * t  # a turn: not a planar motion, so seen from above
    q[:, 3] = -1.0
    q[:, 1] = 1.7 * np.sin(0.5 * np.pi * t)
    return replay_rollout(t, q, robot.nv)


@pytest.fixture(scope="module")
def panda_page(tmp_path_factory):
    robot = panda()
    rollout = _panda_reaching_down(robot)
    path = tmp_path_factory.mktemp("panda") / "p.html"
    viewer.export_html(robot, {"panda": rollout}, path)
    return robot, rollout, path


def test_the_panda_floor_is_under_its_lowest_mesh(panda_page):
    robot, rollout, path = panda_page
    floor, grid, _ = _floor(path, "panda")
    handler = functools.partial(
        yourdfpy.filename_handler_magic, dir=str(EXAMPLE_ROBOTS)
    )
    want = _yourdfpy_lowest(PANDA_URDF, rollout.q, filename_handler=handler)
    assert want < -0.1  # the hand reaches below the base ...
    assert floor == pytest.approx(want, abs=1e-9)  # ... and the floor too
    # At rest, nothing is below the base: the floor is the base.
    at_rest = _scene.lowest_point(robot, robot.neutral()[None])
    assert at_rest == pytest.approx(
        _yourdfpy_lowest(
            PANDA_URDF, [robot.neutral()], filename_handler=handler
        ),
        abs=1e-9,
    )
    # Seen from above, the grid shows, a few times the arm's reach wide.
    assert grid.get("visible", True) is True
    side = 20.0 * grid["scale"][0]  # meshcat's grid is 20 m at scale 1
    assert 2.0 <= side <= 10.0


@pytest.mark.parametrize(
    ("span", "cell"), [(1.0, 0.05), (1.2, 0.1), (3.9, 0.2), (5.0, 0.5)]
)
def test_grid_squares_are_round_and_the_grid_twice_the_span(span, cell):
    assert grid_cell(span) == pytest.approx(cell)
    assert 40 * grid_cell(span) >= 2 * span


def test_the_page_says_how_big_a_grid_square_is(panda_page):
    _, _, path = panda_page
    info, _, _ = decode_page(path)
    text = path.read_text()
    cm = f"{info['grid_cell'] * 100:g} cm"
    assert f"floor grid: {cm} squares" in text


def _captions_of(cmds):
    return {
        c["path"]: c
        for c in cmds
        if c["type"] == "set_object" and c["path"].endswith("/caption")
    }


def _caption_center(cmds, label):
    for c in cmds:
        if (
            c["type"] == "set_transform"
            and c["path"] == f"/meshcat/{label}/caption"
        ):
            return np.array(c["matrix"]).reshape(4, 4).T[:3, 3]
    raise AssertionError(f"no caption transform of {label}")


def test_each_robot_side_by_side_carries_its_own_label(
    arm, fidc_rollout, tmp_path
):
    labels = ["FIDC", "IDC", "CFPD+"]
    path = viewer.export_html(
        arm, dict.fromkeys(labels, fidc_rollout), tmp_path / "p.html"
    )
    _, cmds, _ = decode_page(path)
    captions = _captions_of(cmds)
    assert sorted(captions) == sorted(f"/meshcat/{x}/caption" for x in labels)
    pictures = set()
    tip = _scene.frame_positions(arm, fidc_rollout.q, "tool")
    for label in labels:
        obj = captions[f"/meshcat/{label}/caption"]["object"]
        url = obj["images"][0]["url"]
        assert url.startswith("data:image/png;base64,")
        png = base64.b64decode(url.split(",", 1)[1])
        assert png.startswith(b"\x89PNG")
        assert png == _captions.label_png(label)[0]
        pictures.add(png)
        # Above its own robot (in the robot's coordinates: the caption is
        # a child of the robot's node), over what the arm sweeps.
        center = _caption_center(cmds, label)
        assert center[2] > max(tip[:, 2].max(), 0.0)
        assert tip[:, 0].min() - 0.2 <= center[0] <= 0.2
    assert len(pictures) == len(labels)  # each its own, not one caption


def test_a_single_robot_page_has_no_tag(arm, fidc_rollout, tmp_path):
    _, cmds, _ = decode_page(
        viewer.export_html(arm, fidc_rollout, tmp_path / "p.html")
    )
    assert not _captions_of(cmds)


@pytest.mark.parametrize("text", ["$x$ & <b>", "机器人", "a" * 60])
def test_any_label_becomes_a_picture_without_a_warning(text):
    # pytest turns warnings into errors: a missing glyph would raise.
    png, aspect = _captions.label_png(text)
    assert png.startswith(b"\x89PNG") and aspect >= 1.0
