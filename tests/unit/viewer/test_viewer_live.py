"""Pacing of the live stream and what play() sends."""

from __future__ import annotations

import pytest

from finite_time_ctrl import viewer
from finite_time_ctrl.viewer.live import pace
from tests.viewer_testing import paper_rollout


class FakeClock:
    """A clock that only moves when slept on or when drawing costs time."""

    def __init__(self):
        self.now = 0.0
        self.slept = 0.0

    def __call__(self):
        return self.now

    def sleep(self, s):
        assert s > 0
        self.now += s
        self.slept += s


def test_fast_drawing_shows_every_frame_on_time():
    clock = FakeClock()
    when = []
    shown = pace(
        91,
        30.0,
        lambda k: when.append(clock.now),
        clock=clock,
        sleep=clock.sleep,
    )
    assert shown == list(range(91))
    # Frame k at k / 30 s: 90 frames after the first take 3 s.
    assert when == pytest.approx([k / 30 for k in range(91)], abs=1e-12)


def test_slow_drawing_skips_overdue_frames_and_keeps_time():
    clock = FakeClock()

    def draw(k):
        clock.now += 0.1  # each draw costs three frame periods at 30 fps

    shown = pace(91, 30.0, draw, clock=clock, sleep=clock.sleep)
    # Still ends with the last frame, about when it is due (3 s), not at
    # 91 * 0.1 = 9.1 s as showing every frame late would.
    assert shown[-1] == 90
    assert clock.now == pytest.approx(3.0, abs=0.15)
    assert len(shown) < 40
    assert all(b > a for a, b in zip(shown, shown[1:]))


def test_play_draws_frames_not_control_steps(arm):
    rollout = paper_rollout(arm, "FIDC", 1.0)  # 1001 samples at 1 kHz
    with viewer.MeshcatServer(0) as server:
        sent = []
        send = server.send
        server.send = lambda cmd: (sent.append(cmd.lower()), send(cmd))
        layout = viewer.play(
            arm,
            rollout,
            server=server,
            speed=20.0,
            fps=30.0,
            wait_for_browser=0,
        )
    n_frames = len(viewer.frame_indices(rollout.t, 30.0, 20.0))
    assert layout.n_frames == n_frames == 3  # 1 s at 20x: 0.05 s, 30 fps
    n_visuals = 2 * 5  # robot and ghost, 5 visual objects each
    moves = [
        c
        for c in sent
        if c["type"] == "set_transform" and "/visuals/" in c["path"]
    ]
    # Placed twice while loading (Pinocchio's loadViewerModel, then the
    # first frame), then once per frame shown by pace(), which may skip
    # late frames but always shows the last: far fewer than one per
    # control step (1001).
    assert n_visuals * 3 <= len(moves) <= n_visuals * (2 + n_frames)


def test_repeat_must_be_a_count(arm, fidc_rollout):
    with viewer.MeshcatServer(0) as server:
        with pytest.raises(ValueError, match="repeat must be an integer"):
            viewer.play(arm, fidc_rollout, server=server, repeat=-1)


def test_show_places_the_robot_at_q(arm):
    import numpy as np
    import pinocchio as pin
    import umsgpack

    from finite_time_ctrl.viewer import _scene

    q = np.array([0.7, -0.4])
    with viewer.MeshcatServer(0) as server:
        viz = viewer.show(arm, q, server=server, label="arm")
        cmds = [umsgpack.unpackb(c) for c in server.state.commands()]
    assert viz.viewer.window is server
    gm = _scene.visual_model(arm)
    data, gd = arm.model.createData(), gm.createData()
    pin.forwardKinematics(arm.model, data, q)
    pin.updateGeometryPlacements(arm.model, data, gm, gd)
    placed = {
        c["path"]: np.array(c["matrix"]).reshape(4, 4).T
        for c in cmds
        if c["type"] == "set_transform"
    }
    for g, obj in enumerate(gm.geometryObjects):
        T = placed[f"/meshcat/arm/robot/visuals/{obj.name}"]
        np.testing.assert_allclose(T, gd.oMg[g].homogeneous, atol=1e-12)


def test_show_checks_q(arm):
    import finite_time_ctrl as ftc

    with viewer.MeshcatServer(0) as server:
        with pytest.raises(
            ftc.ShapeError,
            match=r"q has shape \(3,\) but "
            r"the robot has nq=2",
        ):
            viewer.show(arm, [0.0, 0.0, 0.0], server=server)
