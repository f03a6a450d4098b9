"""Self-contained HTML pages that play rollouts with no server, no network.

A page holds meshcat's browser client, every mesh, and a meshcat
animation: one position track and one quaternion track per visual object,
sampled at ``fps`` frames per second from the rollout (not at its 1 kHz).
The tracks are float32 typed arrays (three.js ``KeyframeTrack`` takes
``times``/``values`` arrays directly), and the client and the scene are
gzip-compressed inside the page and inflated by the browser's own
``DecompressionStream``.
"""

from __future__ import annotations

import base64
import gzip
import html as _html
import json
import struct
from pathlib import Path

import meshcat
import numpy as np
import pinocchio as pin
import umsgpack
from meshcat.geometry import threejs_type

from ..exceptions import SettingError
from ..outputs import atomic_write_text
from ..robot import Robot
from . import _layout, _scene
from ._tree import SceneState

_CLIENT = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
#: Meshes larger than this (in bytes, all files) get no ghost by default:
#: a ghost embeds every mesh a second time.
GHOST_MESH_BUDGET = 2_000_000


class RecordingWindow:
    """A meshcat window that keeps the scene instead of sending it.

    Give it to ``meshcat.Visualizer(window=...)``; Pinocchio's
    ``MeshcatVisualizer`` then draws into it as into a live server.
    """

    def __init__(self):
        """Start with an empty scene."""
        self.state = SceneState()

    def send(self, command) -> None:
        """Record a meshcat command."""
        self.state.record(command)


class _SetAnimation:
    """A ``set_animation`` command with float32 typed-array tracks."""

    def __init__(self, clips, play=True):
        self.clips = clips
        self.play = play

    def lower(self):
        return {
            "type": "set_animation",
            "path": "",
            "animations": self.clips,
            # Loop forever; meshcat's default plays once, then resets to
            # the first frame.
            "options": {"play": self.play, "repetitions": float("inf")},
        }


def _f32(x) -> umsgpack.Ext:
    x = np.ascontiguousarray(x, dtype=np.float32)
    _, code = threejs_type(x.dtype)
    return umsgpack.Ext(code, x.tobytes())


def animation_clips(layout, fps: float, speed: float) -> list[dict]:
    """Return meshcat animation clips of every visual object in ``layout``.

    Track times are in frames at ``fps``: frame ``k`` plays at
    ``k / fps`` seconds of animation time, which is simulation time
    ``(t - t[0]) / speed``.
    """
    clips = []
    for actor, r, idx in zip(layout.actors, layout.rollouts, layout.frames):
        times = _f32((r.t[idx] - r.t[0]) / speed * fps)
        for viz, qs in ((actor.viz, r.q[idx]), (actor.ghost, r.q_d[idx])):
            if viz is None:
                continue
            pos, quat = _scene.placements(viz, qs)
            for g, obj in enumerate(viz.visual_model.geometryObjects):
                path = "/meshcat/" + viz.getViewerNodeName(
                    obj, pin.GeometryType.VISUAL
                )
                clips.append(
                    {
                        "path": path,
                        "clip": {
                            "fps": float(fps),
                            "name": "default",
                            "tracks": [
                                {
                                    "name": ".position",
                                    "type": "vector3",
                                    "times": times,
                                    "values": _f32(pos[g]),
                                },
                                {
                                    "name": ".quaternion",
                                    "type": "quaternion",
                                    "times": times,
                                    "values": _f32(quat[g]),
                                },
                            ],
                        },
                    }
                )
    return clips


def mesh_bytes(robot: Robot) -> int:
    """Return the total size of the mesh files the robot's visuals use."""
    total = 0
    for obj in _scene.visual_model(robot).geometryObjects:
        path = Path(obj.meshPath)
        if obj.meshPath and path.is_file():
            total += path.stat().st_size
    return total


def export_html(
    robot: Robot,
    rollouts,
    path,
    *,
    fps: float = 30.0,
    speed: float = 1.0,
    ghost="auto",
    traces: bool = True,
    ee_frame: str | None = None,
    title: str | None = None,
) -> Path:
    """Write a self-contained HTML page that plays rollouts of ``robot``.

    The page needs no server and no network: open it from disk. It loops
    the animation; meshcat's control panel (top right, "Open Controls")
    has play, pause and a time slider. Several rollouts are drawn side by
    side, left to right in the order given.

    Args:
        robot: The robot the rollouts were simulated on (its URDF gives the
            meshes).
        rollouts: A :class:`~finite_time_ctrl.Rollout`, a mapping
            ``{label: Rollout}``, or a sequence of rollouts.
        path: The ``.html`` file to write; parent directories are made.
        fps: Animation frames per second, > 0; the page's size grows
            linearly with it (36 bytes per object per frame).
        speed: Simulation seconds per animation second, > 0.
        ghost: Draw a translucent robot at the desired configuration q_d:
            ``True``, ``False``, or ``"auto"`` (only if the meshes total at
            most :data:`GHOST_MESH_BUDGET` bytes, as each ghost embeds them
            again).
        traces: Draw the end-effector paths, desired (white) and actual
            (magenta).
        ee_frame: Frame whose path is traced; by default the frame a
            task-space law tracks, else the arm's tip.
        title: Page title and caption; by default the labels.

    Returns:
        The path written.

    Raises:
        ShapeError: If a rollout does not match the robot.
        ModelError: If the robot has no URDF or a mesh is missing, or
            ``ee_frame`` is not one of its frames.
        SettingError: If ``fps``, ``speed`` or ``ghost`` is invalid.
    """
    page = page_html(
        robot,
        rollouts,
        fps=fps,
        speed=speed,
        ghost=ghost,
        traces=traces,
        ee_frame=ee_frame,
        title=title,
    )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # Atomic: a page interrupted or failed half-way never replaces one
    # that plays.
    return atomic_write_text(path, page)


def page_html(
    robot: Robot,
    rollouts,
    *,
    fps: float = 30.0,
    speed: float = 1.0,
    ghost="auto",
    traces: bool = True,
    ee_frame: str | None = None,
    title: str | None = None,
) -> str:
    """Return the self-contained page of :func:`export_html` as text.

    The same arguments and errors as :func:`export_html`, without the
    file; :func:`~finite_time_ctrl.viewer.inline` puts it in a notebook.
    """
    if ghost == "auto":
        ghost = mesh_bytes(robot) <= GHOST_MESH_BUDGET
    elif not isinstance(ghost, bool):
        raise SettingError(
            f"ghost must be True, False or 'auto'; got ghost={ghost!r}"
        )
    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    layout = _layout.build(
        vis,
        robot,
        rollouts,
        fps=fps,
        speed=speed,
        ghost=ghost,
        traces=traces,
        ee_frame=ee_frame,
    )
    window.send(_SetAnimation(animation_clips(layout, fps, speed)))
    labels = [a.label for a in layout.actors]
    durations = [float(r.t[-1] - r.t[0]) / speed for r in layout.rollouts]
    info = {
        "labels": labels,
        "duration": max(durations),
        "fps": float(fps),
        "speed": float(speed),
        "meshes": sum(
            len(v.visual_model.geometryObjects)
            for a in layout.actors
            for v in a.visualizers()
        ),
        "robot": robot.name,
        "ghost": bool(ghost),
        "traces": bool(traces),
        "grid_cell": layout.grid_cell,
    }
    title = title or f"{robot.name}: {' | '.join(labels)}"
    return render_page(window.state.commands(), info, title)


def _gzip_b64(data: bytes) -> str:
    return base64.b64encode(gzip.compress(data, 9, mtime=0)).decode("ascii")


#: What JSON may not hold verbatim inside ``<script>``: ``<`` and ``>``
#: (``</script>`` ends the element, ``<!--`` changes how the HTML parser
#: reads the rest of it), ``&``, and U+2028/U+2029 (line terminators in
#: older JavaScript engines). Each becomes its ``\\uXXXX`` escape, which
#: JSON and JavaScript both read back as the same character.
_SCRIPT_UNSAFE = {
    "<": "\\u003c",
    ">": "\\u003e",
    "&": "\\u0026",
    "\u2028": "\\u2028",
    "\u2029": "\\u2029",
}


def script_json(value) -> str:
    """Return ``value`` as JSON safe to embed in an HTML ``<script>``.

    The result is valid JSON and a JavaScript expression with the same
    value; it contains no ``<``, ``>`` or ``&`` and no U+2028/U+2029, so
    no string in ``value`` can close the script element or start markup.

    Args:
        value: A JSON-able value.
    """
    text = json.dumps(value)
    for char, escape in _SCRIPT_UNSAFE.items():
        text = text.replace(char, escape)
    return text


def _length(metres: float) -> str:
    """Return ``0.05`` as ``"5 cm"``, ``2.0`` as ``"2 m"``."""
    if metres < 1.0:
        return f"{metres * 100:g} cm"
    return f"{metres:g} m"


def render_page(commands: list[bytes], info: dict, title: str) -> str:
    """Return the HTML of a page that replays ``commands`` on load.

    Args:
        commands: Packed meshcat commands, in order.
        info: JSON-able facts exposed to scripts as ``window.ftcInfo``;
            embedded with :func:`script_json`.
        title: The page title and caption, HTML-escaped here (pass plain
            text, not markup).
    """
    scene = b"".join(struct.pack("<I", len(c)) + c for c in commands)
    caption = _html.escape(title)
    legend = (
        "left to right: " + " · ".join(_html.escape(x) for x in info["labels"])
        if len(info["labels"]) > 1
        else ""
    )
    keys = []
    if info.get("ghost"):
        keys.append("translucent: desired q<sub>d</sub>")
    if info.get("traces"):
        keys.append(
            "<span style='color:#fff'>white</span>: desired tip path, "
            "<span style='color:#e8187a'>magenta</span>: actual"
        )
    if info.get("grid_cell"):
        keys.append(f"floor grid: {_length(info['grid_cell'])} squares")
    return _PAGE.format(
        title=caption,
        caption=caption,
        legend=legend,
        keys=" · ".join(keys),
        info=script_json(info),
        client=_gzip_b64(_CLIENT.read_bytes()),
        scene=_gzip_b64(scene),
    )


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; background: #191970; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#ftc-caption {{ position: absolute; left: 12px; top: 10px;
  font: 14px/1.4 sans-serif; color: #fff; text-shadow: 0 0 3px #000;
  pointer-events: none; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="ftc-caption"><b>{caption}</b><br>{legend}<br>{keys}</div>
<script>
window.ftcInfo = {info};
window.ftcReady = false;
(async function () {{
  async function inflate(b64) {{
    const raw = Uint8Array.from(atob(b64), c => c.charCodeAt(0));
    const stream = new Blob([raw]).stream()
      .pipeThrough(new DecompressionStream("gzip"));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }}
  const client = new TextDecoder().decode(await inflate("{client}"));
  const tag = document.createElement("script");
  tag.text = client;
  document.head.appendChild(tag);
  window.viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  const scene = await inflate("{scene}");
  const view = new DataView(scene.buffer);
  let offset = 0;
  while (offset < scene.length) {{
    const n = view.getUint32(offset, true);
    offset += 4;
    viewer.handle_command_bytearray(scene.slice(offset, offset + n));
    offset += n;
  }}
  window.ftcReady = true;
}})().catch(err => {{
  document.getElementById("ftc-caption").textContent =
    "This page could not load its scene: " + err;
  window.ftcError = String(err);
}});
</script>
</body>
</html>
"""
