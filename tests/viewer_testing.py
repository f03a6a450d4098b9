"""Helpers of the viewer tests: paper rollouts, ``ftc view`` processes,
pixel statistics of browser screenshots.

tests/ is on ``sys.path`` (it holds the root conftest.py), so test modules
anywhere below import this as ``tests.viewer_testing``.
"""

from __future__ import annotations

import io
import os
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import finite_time_ctrl as ftc
from finite_time_ctrl.paper import paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory
from tests.rollouts import replay_rollout

#: example-robot-data's robots (a dependency of finite_time_ctrl).
EXAMPLE_ROBOTS = (
    Path(pin.__file__).parents[4] / "share" / "example-robot-data" / "robots"
)
PANDA_URDF = EXAMPLE_ROBOTS / "panda_description" / "urdf" / "panda.urdf"


def panda():
    """The Panda of example-robot-data, meshes and all."""
    dirs = [str(EXAMPLE_ROBOTS), str(EXAMPLE_ROBOTS.parents[1])]
    return ftc.Robot(
        pin.buildModelFromUrdf(str(PANDA_URDF)),
        name="panda",
        urdf_path=PANDA_URDF,
        package_dirs=dirs,
    )


def swing(robot, joint=0, n=31, duration=1.0, amplitude=1.0):
    """A rollout that swings one joint from the neutral configuration."""
    t = np.linspace(0.0, duration, n)
    q = np.tile(robot.neutral(), (n, 1))
    q[:, joint] += amplitude * np.sin(np.pi * t / duration)
    return replay_rollout(t, q, robot.nv)


#: Browser viewport of the browser tests [px].
WIDTH, HEIGHT = 960, 540


def paper_rollout(robot, name="FIDC", t_final=1.0):
    """A rollout of the paper's setting, q(0) = (2, -1), dt = 1 ms."""
    return ftc.simulate(
        robot,
        paper_controllers(robot)[name],
        PaperTrajectory(),
        [2.0, -1.0],
        t_final=t_final,
        dt=1e-3,
    )


def children(pid):
    try:
        return Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    except FileNotFoundError:
        return []


def port_is_free(port):
    """Whether a new server could listen on ``port`` now.

    With SO_REUSEADDR, as servers (ours included) bind: connections a
    browser had open linger in TIME_WAIT after the server exits, which
    only a plain bind would trip on; a socket still listening makes this
    bind fail on Linux.
    """
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
        return True


def start_view(npz, *extra):
    """Start ``ftc view`` in a subprocess; return (process, url, port)."""
    return start_ftc("view", str(npz), "--port", "0", *extra)


def start_ftc(*args):
    """Start ``ftc ARGS`` that serves; return (process, url, port)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "finite_time_ctrl", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    deadline = time.monotonic() + 60
    line = ""
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        match = re.search(r"Open (http://127\.0\.0\.1:(\d+)/static/)", line)
        if match:
            return proc, match[1], int(match[2])
        if proc.poll() is not None:
            break
    proc.kill()
    raise AssertionError(f"no URL printed: {line!r} {proc.stderr.read()}")


def count_meshes_js():
    return (
        "() => { let n = 0; viewer.scene.traverse(o => { if (o.isMesh "
        "&& o.geometry && o.geometry.attributes.position && "
        "o.geometry.attributes.position.count > 0) n++; }); return n; }"
    )


def wait_for_meshes(page, n, timeout=30_000):
    """Wait until ``n`` meshes with vertices are in the scene.

    A screenshot taken before shows an empty scene.
    """
    page.wait_for_function(
        f"() => typeof viewer !== 'undefined' && ({count_meshes_js()})() "
        f">= {n}",
        timeout=timeout,
    )


def rendered(page):
    """Wait for two animation frames: the scene is drawn after a change."""
    page.evaluate(
        "() => new Promise(r => requestAnimationFrame("
        "() => requestAnimationFrame(r)))"
    )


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
    area = 0.3 * 0.2 + 0.08 * 0.81 + 0.06 * 1.26 + np.pi * 0.16**2
    px_per_m = HEIGHT / (2 * distance * np.tan(np.radians(75 / 2)))
    return area * px_per_m**2 / (WIDTH * HEIGHT)
