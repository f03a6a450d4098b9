"""An executed notebook's inline replay draws in a real browser.

The paper's tour is run on a kernel (as ``tests/unit/notebooks``), saved
and read back from disk (a notebook reopened), and its replay cell's HTML
is put in a page the way JupyterLab shows an output: as ``innerHTML``,
where no top-level script runs. The replay must draw with no kernel and
no server: the robot's pixels appear, and move when the animation is
seeked.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.unit.notebooks.test_gallery import EXAMPLES, execute, outputs
from tests.viewer_testing import changed_fraction

nbformat = pytest.importorskip("nbformat")

pytestmark = pytest.mark.browser

_HOST = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>output cell</title></head>
<body style="margin:0"><div id="output" style="width:900px"></div>
<script>document.getElementById("output").innerHTML = {html};</script>
</body></html>
"""


def _frame_shot(page):
    from io import BytesIO

    from PIL import Image

    png = page.locator("iframe.ftc-inline-viewer").screenshot()
    return np.asarray(Image.open(BytesIO(png)).convert("RGB"), dtype=int)


def test_the_saved_notebooks_replay_draws(page, tmp_path, monkeypatch):
    nb = execute(EXAMPLES / "paper_2dof_tour.ipynb", tmp_path, monkeypatch)
    saved = tmp_path / "tour.ipynb"
    nbformat.write(nb, saved)
    reopened = nbformat.read(saved, as_version=4)
    cells = [c for c in reopened.cells if c.cell_type == "code"]
    replay = next(
        outputs(c)["text/html"]
        for c in cells
        if "ftc-inline-viewer" in outputs(c).get("text/html", "")
    )
    host = tmp_path / "cell.html"
    safe = json.dumps(replay).replace("</", "<\\/")
    host.write_text(_HOST.format(html=safe))
    page.goto(host.as_uri())
    page.wait_for_selector("iframe.ftc-inline-viewer")
    frame = next(f for f in page.frames if f is not page.main_frame)
    frame.wait_for_function("window.ftcReady === true", timeout=60_000)
    n = frame.evaluate("window.ftcInfo.meshes")
    frame.wait_for_function(
        "() => { let k = 0; viewer.scene.traverse(o => { if (o.isMesh && "
        "o.geometry && o.geometry.attributes.position && "
        "o.geometry.attributes.position.count > 0) k++; }); "
        f"return k >= {n}; }}",
        timeout=60_000,
    )

    def seek(t):
        frame.evaluate(
            f"() => {{ viewer.animator.pause(); viewer.animator.seek({t}); }}"
        )
        frame.evaluate(
            "() => new Promise(r => requestAnimationFrame("
            "() => requestAnimationFrame(r)))"
        )

    seek(0.0)
    start = _frame_shot(page)
    seek(0.45)
    later = _frame_shot(page)
    for label in frame.evaluate("window.ftcInfo.labels"):
        frame.evaluate(
            f"""() => {{ viewer.scene_tree.find(["meshcat", "{label}"])
            .object.visible = false; viewer.set_dirty(); }}"""
        )
    seek(0.45)
    empty = _frame_shot(page)
    # The robots are drawn: hiding them changes at least half the pixels
    # their parts project to (the paper's arm covers 0.31 m^2 face on,
    # tests/viewer_testing.arm_pixel_fraction; two of them here, seen
    # through meshcat's 75 degree field of view at the camera's distance);
    # the motion over 0.45 s (link 2 turns by more than 0.3 rad) moves a
    # tenth of them.
    h, w = later.shape[:2]
    distance = frame.evaluate("() => viewer.camera.position.length()")
    px_per_m = h / (2 * distance * np.tan(np.radians(75 / 2)))
    expected = 2 * 0.31 * px_per_m**2 / (w * h)
    assert changed_fraction(later, empty) > 0.5 * expected
    assert changed_fraction(start, later) > 0.1 * expected
