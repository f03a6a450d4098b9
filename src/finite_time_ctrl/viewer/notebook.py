"""The viewer in a notebook: an inline replay, or the live page in a cell.

:func:`inline` puts the self-contained page of
:func:`~finite_time_ctrl.viewer.export_html` in the output cell, inside an
``<iframe srcdoc=...>``: the page is part of the saved notebook, so it
plays with no server and no kernel, and again when the notebook is
reopened (Jupyter shows the HTML outputs of a trusted notebook, the ones
its user ran; one received from someone else plays once trusted, File >
Trust Notebook). The page's scripts run in the iframe, sandboxed away
from the notebook (``allow-scripts`` only: no access to the notebook's
page, its cookies or its kernel). Nothing is executed by the output cell
itself, as JupyterLab runs no ``<script>`` of an HTML output.

:func:`live_frame` shows the page of a running
:class:`~finite_time_ctrl.viewer.MeshcatServer` in a cell; then
:func:`~finite_time_ctrl.viewer.play` streams into it from the kernel.
"""

from __future__ import annotations

import html as _html

from ..exceptions import SettingError
from .html import page_html

#: Height of the frame in the output cell [CSS pixels].
HEIGHT = 480


class InlineViewer:
    """An HTML replay that a notebook shows as the cell's output.

    Attributes:
        page: The self-contained page (HTML text).
        height: The frame's height [CSS pixels].
    """

    def __init__(self, page: str, height: int = HEIGHT):
        """Keep the page (see :func:`inline`)."""
        self.page = page
        self.height = _height(height)

    def _repr_html_(self) -> str:
        """Return the iframe that holds the page."""
        return (
            f"<iframe class='ftc-inline-viewer' sandbox='allow-scripts' "
            f"style='width:100%; height:{self.height}px; border:0' "
            f'srcdoc="{_html.escape(self.page, quote=True)}"></iframe>'
        )

    def save(self, path):
        """Write the page as an ``.html`` file; return its path."""
        from pathlib import Path

        from ..outputs import atomic_write_text

        return atomic_write_text(Path(path), self.page)

    def __repr__(self) -> str:
        """Say what it is and its size."""
        return f"InlineViewer({len(self.page) / 1e6:.2f} MB page)"


class LiveFrame:
    """A live meshcat page of a running server, shown in a cell.

    Attributes:
        url: The page's URL (on 127.0.0.1).
        height: The frame's height [CSS pixels].
    """

    def __init__(self, url: str, height: int = HEIGHT):
        """Keep the URL (see :func:`live_frame`)."""
        self.url = url
        self.height = _height(height)

    def _repr_html_(self) -> str:
        """Return the iframe that loads the live page."""
        return (
            f"<iframe class='ftc-live-viewer' "
            f"style='width:100%; height:{self.height}px; border:0' "
            f'src="{_html.escape(self.url, quote=True)}"></iframe>'
        )

    def __repr__(self) -> str:
        """Show the URL."""
        return f"LiveFrame(url={self.url!r})"


def inline(robot, rollouts, *, height: int = HEIGHT, **options):
    """Return an inline replay of rollouts for a notebook's output cell.

    Args:
        robot: The robot the rollouts were simulated on.
        rollouts: A :class:`~finite_time_ctrl.Rollout`, ``{label:
            Rollout}`` or a sequence of rollouts.
        height: Height of the frame in the cell [CSS pixels], 100 to 4000.
        **options: ``fps``, ``speed``, ``ghost``, ``traces``,
            ``ee_frame``, ``title`` of
            :func:`~finite_time_ctrl.viewer.export_html`.

    Returns:
        An :class:`InlineViewer`; as the last expression of a cell it is
        shown there (or pass it to ``IPython.display.display``).

    Raises:
        ShapeError: If a rollout does not match the robot.
        ModelError: If the robot cannot be drawn.
        SettingError: If an option or ``height`` is invalid.
    """
    return InlineViewer(page_html(robot, rollouts, **options), height)


def live_frame(server=None, *, height: int = HEIGHT) -> LiveFrame:
    """Return the live page of ``server`` to show in a notebook's cell.

    Show it, then stream with :func:`~finite_time_ctrl.viewer.play` (its
    ``server=`` the same, ``wait_for_browser`` a few seconds for the frame
    to connect). The page needs the kernel's machine: it is served on
    127.0.0.1 only.

    Args:
        server: A :class:`~finite_time_ctrl.viewer.MeshcatServer`; the
            default server (:func:`~finite_time_ctrl.viewer.default_server`)
            if omitted.
        height: Height of the frame [CSS pixels], 100 to 4000.
    """
    from .live import default_server

    server = server or default_server()
    return LiveFrame(server.url, height)


def _height(height) -> int:
    if not (isinstance(height, int) and 100 <= height <= 4000):
        raise SettingError(
            f"height must be an integer in [100, 4000] CSS pixels; got "
            f"height={height!r}"
        )
    return height


__all__ = ["InlineViewer", "LiveFrame", "inline", "live_frame"]
