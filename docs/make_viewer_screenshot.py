"""Regenerate docs/viewer.png: the paper's four controllers side by side.

Usage: ``python docs/make_viewer_screenshot.py`` (needs the ``browser``
extra and /usr/bin/chromium). The picture is the page ``ftc paper --html``
writes as ``all.html``, paused at t = 0.4 s, while the controllers are still
pulling the arm from q(0) = (2, -1) onto the reference.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

import finite_time_ctrl as ftc
from finite_time_ctrl import viewer
from finite_time_ctrl.trajectories import PaperTrajectory

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))
from viewer_testing import paper_controllers  # noqa: E402

FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu",
    "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update",
    "--disable-sync",
]


def main(t_shot: float = 0.4) -> Path:
    """Write docs/viewer.png and return its path."""
    from playwright.sync_api import sync_playwright

    arm = ftc.load_robot("paper_2dof")
    rollouts = {
        name: ftc.simulate(arm, c, PaperTrajectory(), [2.0, -1.0],
                           t_final=5.0, dt=1e-3)
        for name, c in paper_controllers(arm).items()
    }
    tmp = Path(tempfile.mkdtemp())
    page_path = viewer.export_paper_html(rollouts, tmp, robot=arm)["all"]
    out = HERE / "viewer.png"
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(tmp / "profile"), executable_path="/usr/bin/chromium",
            headless=True, args=FLAGS,
            viewport={"width": 1200, "height": 560},
        )
        page = ctx.new_page()
        page.goto(page_path.as_uri())
        page.wait_for_function("window.ftcReady === true", timeout=60_000)
        page.evaluate(f"() => {{ viewer.animator.pause(); "
                      f"viewer.animator.seek({t_shot}); }}")
        page.evaluate("() => new Promise(r => requestAnimationFrame("
                      "() => requestAnimationFrame(r)))")
        page.screenshot(path=str(out))
        ctx.close()
    return out


if __name__ == "__main__":
    np.seterr(all="raise")
    print(main())
