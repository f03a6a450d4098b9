"""Headless Chromium for the browser tests, and pixel statistics.

Debian's ``chromium`` is driven by PyPI's ``playwright`` (never
``playwright install``). In CI (``CI=true``) a missing browser is a
failure, not a skip: these tests must run there.
"""

from __future__ import annotations

import io
import os
import shutil

import numpy as np
import pytest

CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu",
    "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update",
    "--disable-sync",
]
WIDTH, HEIGHT = 960, 540


def _unavailable(reason):
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"browser tests must run in CI: {reason}")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def browser_context(tmp_path_factory):
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("playwright is not installed: pip install "
                     "'finite_time_ctrl[browser]'")
    if not (os.path.exists(CHROMIUM) or shutil.which("chromium")):
        _unavailable(f"{CHROMIUM} is missing: apt-get install chromium")
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")),
            executable_path=CHROMIUM, headless=True, args=FLAGS,
            viewport={"width": WIDTH, "height": HEIGHT},
        )
        yield ctx
        ctx.close()


@pytest.fixture
def page(browser_context):
    page = browser_context.new_page()
    errors = []
    page.on("pageerror", lambda err: errors.append(str(err)))
    yield page
    page.close()
    assert errors == [], f"the page raised: {errors}"


def count_meshes_js():
    return ("() => { let n = 0; viewer.scene.traverse(o => { if (o.isMesh "
            "&& o.geometry && o.geometry.attributes.position && "
            "o.geometry.attributes.position.count > 0) n++; }); return n; }")


def wait_for_meshes(page, n, timeout=30_000):
    """Wait until ``n`` meshes with vertices are in the scene.

    A screenshot taken before shows an empty scene.
    """
    page.wait_for_function(
        f"() => typeof viewer !== 'undefined' && ({count_meshes_js()})() "
        f">= {n}", timeout=timeout,
    )


def rendered(page):
    """Wait for two animation frames: the scene is drawn after a change."""
    page.evaluate("() => new Promise(r => requestAnimationFrame("
                  "() => requestAnimationFrame(r)))")


def shot(page) -> np.ndarray:
    """Return a screenshot as an (H, W, 3) int array."""
    from PIL import Image

    img = Image.open(io.BytesIO(page.screenshot())).convert("RGB")
    return np.asarray(img, dtype=int)


def changed_fraction(a, b, threshold=24):
    """Fraction of pixels whose colour differs by more than ``threshold``.

    ``threshold`` (out of 255, on any channel) is above the dithering of
    the background gradient and below the contrast of any robot part.
    """
    return float(np.mean(np.abs(a - b).max(axis=2) > threshold))


def arm_pixel_fraction(distance):
    """Fraction of the view the paper's arm covers, seen face on.

    The projected area of its visuals (base 0.3 x 0.2, link 1 0.08 x 0.81,
    link 2 0.06 x 1.26, rotor disc of radius 0.16: 0.31 m^2 in all) at
    ``distance`` through meshcat's 75 deg vertical field of view.
    """
    area = 0.3 * 0.2 + 0.08 * 0.81 + 0.06 * 1.26 + np.pi * 0.16 ** 2
    px_per_m = HEIGHT / (2 * distance * np.tan(np.radians(75 / 2)))
    return area * px_per_m ** 2 / (WIDTH * HEIGHT)
