"""The static page and the live stream, in a real headless Chromium."""

from __future__ import annotations

import signal
import time

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import viewer
from finite_time_ctrl.viewer import _scene
from tests.viewer_testing import (
    arm_pixel_fraction,
    changed_fraction,
    children,
    panda,
    paper_rollout,
    port_is_free,
    rendered,
    shot,
    start_view,
    swing,
    wait_for_meshes,
)

pytestmark = pytest.mark.browser

#: How long the live replay may take to move the arm [s]: generous, since
#: the test waits for the motion itself (a loaded machine streams slowly).
MOVE_TIMEOUT = 120.0


@pytest.fixture(scope="module")
def arm():
    return ftc.load_robot("paper_2dof")


@pytest.fixture(scope="module")
def rollout(arm):
    return paper_rollout(arm, "FIDC", t_final=2.0)


def _camera_distance(page):
    return page.evaluate("() => viewer.camera.position.length()")


def _hide(page, label, *below):
    path = ", ".join(f'"{x}"' for x in ("meshcat", label, *below))
    page.evaluate(f"""() => {{
        viewer.scene_tree.find([{path}]).object.visible = false;
        viewer.set_dirty(); }}""")
    rendered(page)


def _seek(page, t):
    page.evaluate(
        f"() => {{ viewer.animator.pause(); viewer.animator.seek({t}); }}"
    )
    rendered(page)


def test_static_page_draws_and_plays_the_rollout(page, arm, rollout, tmp_path):
    path = viewer.export_html(arm, {"FIDC": rollout}, tmp_path / "FIDC.html")
    page.goto(path.resolve().as_uri())
    page.wait_for_function("window.ftcReady === true", timeout=30_000)
    info = page.evaluate("window.ftcInfo")
    wait_for_meshes(page, info["meshes"])
    assert page.evaluate("() => viewer.animator.duration") == pytest.approx(
        2.0, abs=1e-6
    )

    # Where three.js puts link 2 at two animation times is where Pinocchio
    # puts it at the samples nearest those times (frames 15 and 45 at 30
    # fps: keyframes, so no interpolation; float32 tracks).
    gm = _scene.visual_model(arm)
    g = gm.getGeometryId("link2_0")
    data, gd = arm.model.createData(), gm.createData()
    shots = {}
    for t in (0.5, 1.5):
        _seek(page, t)
        got = page.evaluate("""() => viewer.scene_tree.find(["meshcat",
            "FIDC", "robot", "visuals", "link2_0"]).object.position
            .toArray()""")
        k = int(round(t / 1e-3))
        pin.forwardKinematics(arm.model, data, rollout.q[k])
        pin.updateGeometryPlacements(arm.model, data, gm, gd)
        np.testing.assert_allclose(got, gd.oMg[g].translation, atol=1e-5)
        shots[t] = shot(page)

    _hide(page, "FIDC")
    empty = shot(page)
    empty_again = shot(page)
    # The statistic is not noise: an unchanged scene renders identically.
    assert changed_fraction(empty, empty_again) == 0.0
    expected = arm_pixel_fraction(_camera_distance(page))
    # The robot is drawn: at least half the pixels its parts project to
    # differ from the empty scene (the ghost and traces add more).
    assert changed_fraction(shots[0.5], empty) > 0.5 * expected
    # It moves: q changes by more than 0.4 rad between the two times, so
    # link 2 alone (a third of the arm's area) leaves its old pixels.
    assert changed_fraction(shots[0.5], shots[1.5]) > 0.2 * expected


def test_side_by_side_page_draws_every_controller(
    page, arm, rollout, tmp_path
):
    rollouts = {"FIDC": rollout, "IDC": rollout}
    path = viewer.export_html(arm, rollouts, tmp_path / "all.html")
    page.goto(path.resolve().as_uri())
    page.wait_for_function("window.ftcReady === true", timeout=30_000)
    wait_for_meshes(page, page.evaluate("window.ftcInfo.meshes"))
    _seek(page, 1.0)
    both = shot(page)
    _hide(page, "IDC")
    left = shot(page)
    _hide(page, "FIDC")
    empty = shot(page)
    expected = arm_pixel_fraction(_camera_distance(page))
    assert changed_fraction(both, left) > 0.5 * expected  # IDC, right
    assert changed_fraction(left, empty) > 0.5 * expected  # FIDC, left
    # Side by side, not on top of each other: IDC's pixels are right of
    # the centre, FIDC's left of it.
    cols_idc = np.nonzero((np.abs(both - left).max(axis=2) > 24).any(0))[0]
    cols_fidc = np.nonzero((np.abs(left - empty).max(axis=2) > 24).any(0))[0]
    assert cols_fidc.max() < cols_idc.min()


def test_each_robot_side_by_side_shows_its_own_tag(
    page, arm, rollout, tmp_path
):
    rollouts = {"FIDC": rollout, "IDC": rollout}
    path = viewer.export_html(arm, rollouts, tmp_path / "all.html")
    page.goto(path.resolve().as_uri())
    page.wait_for_function("window.ftcReady === true", timeout=30_000)
    wait_for_meshes(page, page.evaluate("window.ftcInfo.meshes"))
    _seek(page, 1.0)
    with_tags = shot(page)
    for label in rollouts:
        _hide(page, label, "caption")
    without = shot(page)
    _hide(page, "IDC")
    _hide(page, "FIDC")
    empty = shot(page)
    # The tags are drawn (their picture has loaded), one over each arm:
    # a tag's pixels lie above its robot's, on its side of the page.
    tags = np.abs(with_tags - without).max(axis=2) > 24
    arms = np.abs(without - empty).max(axis=2) > 24
    assert tags.any()
    w = tags.shape[1]
    for side in (slice(0, w // 2), slice(w // 2, w)):
        tag_rows = np.nonzero(tags[:, side].any(axis=1))[0]
        arm_rows = np.nonzero(arms[:, side].any(axis=1))[0]
        assert tag_rows.size and arm_rows.size
        assert tag_rows.max() < arm_rows.min()


def test_meshes_of_a_urdf_are_drawn(page, tmp_path):
    robot = panda()
    path = viewer.export_html(
        robot, {"panda": swing(robot, amplitude=1.5)}, tmp_path / "panda.html"
    )
    page.goto(path.resolve().as_uri())
    page.wait_for_function("window.ftcReady === true", timeout=60_000)
    # 11 COLLADA meshes (no ghost: 10.6 MB of mesh files is over budget).
    wait_for_meshes(page, 11, timeout=60_000)
    _seek(page, 0.0)
    start = shot(page)
    _seek(page, 0.5)
    middle = shot(page)
    _hide(page, "panda")
    empty = shot(page)
    # The Panda is ~1 m tall and 0.1-0.2 m wide: framed to fill the view's
    # height, it covers a few percent of it at the least.
    assert changed_fraction(start, empty) > 0.02
    # Joint 1 turns by 1.5 rad about the vertical between the two times;
    # the arm is straight up, so the hand's offset swings round.
    assert changed_fraction(start, middle) > 0.002


def test_live_replay_in_the_browser_and_clean_exit(
    page, arm, rollout, tmp_path
):
    npz = rollout.save(tmp_path / "FIDC.npz")
    # It replays until Ctrl-C (no --once), however slow the machine: the
    # test waits for the arm to move, not for a fixed time (a
    # 1 s sleep between screenshots failed 2 times in 3 on a loaded
    # machine), and the SIGINT below lands mid-stream.
    proc, url, port = start_view(npz, "--speed", "0.25")
    try:
        page.goto(url)
        wait_for_meshes(page, 10)  # 5 visuals, robot and ghost
        rendered(page)
        first = shot(page)
        expected = arm_pixel_fraction(_camera_distance(page))
        deadline = time.monotonic() + MOVE_TIMEOUT
        while True:
            rendered(page)
            later = shot(page)
            if changed_fraction(first, later) > 0.2 * expected:
                break  # the stream moved the arm
            assert time.monotonic() < deadline, (
                f"the arm did not move within {MOVE_TIMEOUT} s"
            )
            page.wait_for_timeout(100)
        _hide(page, "FIDC")
        empty = shot(page)
        assert changed_fraction(first, empty) > 0.5 * expected
        assert children(proc.pid) == []
        proc.send_signal(signal.SIGINT)  # Ctrl-C, mid-stream
        assert proc.wait(timeout=20) == 130, proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()
        proc.stderr.close()
    assert port_is_free(port)
