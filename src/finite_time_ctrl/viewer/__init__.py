"""Watch rollouts in a browser: live meshcat streams and static HTML pages.

Built on Pinocchio's ``MeshcatVisualizer``. :func:`play` streams a rollout
to a meshcat page served on localhost, paced at real time (or ``speed``
times it) with 30 to 60 frames per second drawn from the 1 kHz samples;
:func:`export_html` writes a self-contained page that plays it from disk,
and :func:`inline` puts that page in a notebook's output cell.
Both draw the desired motion beside the actual one: a translucent ghost at
``q_d`` and the end-effector paths.
"""

from ..tip_frame import tip_frame as default_ee_frame  # the frame traced
from . import _meshcat  # noqa: F401  (first: see its docstring)
from ._scene import frame_indices, set_camera
from .html import export_html
from .live import default_server, play, serve, show
from .notebook import InlineViewer, LiveFrame, inline, live_frame
from .paper import export_paper_html
from .server import MeshcatServer

__all__ = [
    "InlineViewer",
    "LiveFrame",
    "MeshcatServer",
    "default_ee_frame",
    "default_server",
    "export_html",
    "export_paper_html",
    "frame_indices",
    "inline",
    "live_frame",
    "play",
    "serve",
    "set_camera",
    "show",
]
