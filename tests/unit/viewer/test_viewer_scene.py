"""Frame sampling, end-effector paths, and the camera of the viewer."""

from __future__ import annotations

import math

import meshcat
import numpy as np
import pytest
import umsgpack

import finite_time_ctrl as ftc
from finite_time_ctrl.viewer import _scene, frame_indices
from finite_time_ctrl.viewer.html import RecordingWindow

# Link lengths of bundled/paper_2dof.urdf (joint2 and tool_joint origins).
L1 = 0.8103498542274052
L2 = 1.2587155963302752


@pytest.mark.parametrize(
    "fps,speed", [(30, 1.0), (60, 1.0), (30, 0.25), (24, 3.0)]
)
def test_frames_are_the_samples_nearest_the_frame_times(fps, speed):
    dt = 1e-3
    t = np.arange(5001) * dt  # 5 s at 1 kHz, as in the paper
    idx = frame_indices(t, fps, speed)
    n = math.floor(5.0 * fps / speed + 1e-9) + 1
    wanted = np.arange(n) * speed / fps
    # One frame per 1/fps of wall time, never one per control step ...
    assert len(idx) in (n, n + 1)
    # ... each the nearest sample: within half a sampling period.
    assert np.all(np.abs(t[idx[:n]] - wanted) <= dt / 2 + 1e-12)
    # The final pose is always shown, and time never runs backwards.
    assert idx[-1] == len(t) - 1
    assert np.all(np.diff(idx) >= 0)


def test_frames_of_a_single_sample():
    assert frame_indices(np.array([0.0]), 30).tolist() == [0]


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "30"])
def test_frame_rate_must_be_positive(bad):
    with pytest.raises(ValueError, match=r"fps must be a finite number > 0"):
        frame_indices(np.arange(10) * 1e-3, bad)


def test_tip_path_matches_planar_forward_kinematics(arm, rng):
    qs = rng.uniform(-np.pi, np.pi, size=(20, 2))
    got = _scene.frame_positions(arm, qs, "tool")
    q1, q12 = qs[:, 0], qs[:, 0] + qs[:, 1]
    # Rotations about +y of a chain hanging along -z.
    want = np.stack(
        [
            -(L1 * np.sin(q1) + L2 * np.sin(q12)),
            np.zeros(len(qs)),
            -(L1 * np.cos(q1) + L2 * np.cos(q12)),
        ],
        axis=1,
    )
    np.testing.assert_allclose(got, want, atol=1e-12)


def test_unknown_ee_frame_names_the_frames(arm):
    with pytest.raises(
        ftc.ModelError,
        match=r"ee_frame must name a frame.*"
        r"tool.*got 'hand'",
    ):
        _scene.frame_positions(arm, np.zeros((1, 2)), "hand")


def test_robot_without_urdf_cannot_be_drawn():
    import pinocchio as pin

    robot = ftc.Robot(pin.buildSampleModelManipulator())
    with pytest.raises(ftc.ModelError, match="has no URDF"):
        _scene.visual_model(robot)


def _project(points, target, position, aspect):
    """Pixel coordinates in [-1, 1]^2 of a pinhole camera at position."""
    fwd = target - position
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, [0, 0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    rel = points - position
    depth = rel @ fwd
    tan_v = math.tan(math.radians(75) / 2)
    x = (rel @ right) / depth / (tan_v * aspect)
    y = (rel @ up) / depth / tan_v
    return x, y, depth


@pytest.mark.parametrize("planar", [True, False])
def test_camera_frames_every_point(rng, planar):
    pts = rng.normal(size=(200, 3)) * [1.0, 0.0 if planar else 0.7, 0.6]
    pts += [0.3, -0.2, -1.0]
    target, position = _scene.fit_camera(pts, aspect=16 / 9)
    x, y, depth = _project(pts, target, position, 16 / 9)
    assert np.all(depth > 0)
    # Inside the view with the margin fit_camera leaves (1.2: 83 %).
    assert np.max(np.abs(x)) < 0.9 and np.max(np.abs(y)) < 0.9
    # Not absurdly far either: the points span at least a third of it.
    assert max(np.ptp(x), np.ptp(y)) > 0.66
    if planar:
        # Face on: looking along the plane's normal (y).
        view = (position - target) / np.linalg.norm(position - target)
        assert abs(view[1]) == pytest.approx(1.0, abs=1e-9)


def test_set_camera_uses_meshcat_property_paths():
    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    _scene.set_camera(vis, [0.5, -2.0, 0.25])
    cmds = [umsgpack.unpackb(c) for c in window.state.commands()]
    prop = [c for c in cmds if c["type"] == "set_property"][0]
    assert prop["path"] == "/Cameras/default/rotated/<object>"
    assert prop["property"] == "position"
    # The client turns this frame by +90 deg about x: check that the
    # local position maps back to the world position asked for.
    Rx = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=float)
    np.testing.assert_allclose(Rx @ prop["value"], [0.5, -2.0, 0.25])


@pytest.mark.parametrize("fps, speed", [(1e9, 1.0), (30.0, 1e-9)])
def test_frame_counts_are_bounded_before_allocating(fps, speed):
    """Observed: fps=1e9 or speed=1e-9 ended in MemoryError."""
    from finite_time_ctrl.exceptions import SettingError
    from finite_time_ctrl.viewer._scene import MAX_FRAMES, frame_indices

    t = np.linspace(0.0, 2.0, 2001)
    with pytest.raises(
        SettingError, match=f"more than MAX_FRAMES={MAX_FRAMES}"
    ):
        frame_indices(t, fps, speed)
