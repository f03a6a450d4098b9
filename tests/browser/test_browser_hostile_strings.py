"""Pages built from hostile strings run no injected script.

Every string that reaches an exported page (the robot's name from its
URDF, rollout labels, a saved rollout's ``settings["controller"]``, the
file names ``ftc view`` labels rollouts with) is escaped for its context;
the page still loads its scene and shows the strings as text.
"""

from __future__ import annotations

import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import viewer
from finite_time_ctrl.cli import main
from tests.viewer_testing import swing, wait_for_meshes

pytestmark = pytest.mark.browser

SCRIPT = "</script><script>window.__pwned=1</script>"
HOSTILE = [
    SCRIPT,
    "<!--<script>",
    "<img src=x onerror='window.__pwned=2'>",
    "\u2028\u2029&amp;\"'`${1}",
]


def _load(page, path):
    page.goto(path.resolve().as_uri())
    page.wait_for_function("window.ftcReady === true", timeout=30_000)
    info = page.evaluate("window.ftcInfo")
    wait_for_meshes(page, info["meshes"])
    assert page.evaluate("typeof window.__pwned") == "undefined"
    return info


@pytest.fixture(scope="module")
def arm():
    return ftc.load_robot("paper_2dof")


def test_hostile_labels_and_robot_name_stay_text(page, arm, tmp_path):
    robot = ftc.Robot(
        arm.model,
        name=SCRIPT,
        urdf_path=arm.urdf_path,
        package_dirs=arm.package_dirs,
    )
    rollouts = {label: swing(arm) for label in HOSTILE}
    path = viewer.export_html(robot, rollouts, tmp_path / "page.html")
    info = _load(page, path)
    assert info["labels"] == HOSTILE
    assert info["robot"] == SCRIPT
    assert page.title() == f"{SCRIPT}: {' | '.join(HOSTILE)}"
    caption = page.inner_text("#ftc-caption")
    for label in HOSTILE[:3]:
        assert label in caption


def test_hostile_rollout_file_and_settings_through_ftc_view(
    page, arm, tmp_path
):
    rollout = swing(arm)
    rollout.settings.update(controller=SCRIPT, plant="paper_2dof")
    files = [
        rollout.save(tmp_path / "<!--<script>.npz"),
        rollout.save(tmp_path / "&lt;<script>window.__pwned=3<!--.npz"),
    ]
    out = tmp_path / "view.html"
    assert main(["view", *map(str, files), "--html", str(out)]) == 0
    info = _load(page, out)
    assert info["labels"] == [f.stem for f in files]


def test_a_sequence_of_rollouts_is_labelled_by_the_saved_controller(
    page, arm, tmp_path
):
    rollout = swing(arm)
    rollout.settings["controller"] = SCRIPT
    path = viewer.export_html(arm, [rollout], tmp_path / "seq.html")
    info = _load(page, path)
    assert info["labels"] == [SCRIPT]
