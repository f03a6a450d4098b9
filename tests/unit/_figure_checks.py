"""Geometry checks of matplotlib figures, in display pixels."""

from __future__ import annotations

import numpy as np
from matplotlib.text import Text


def texts(fig) -> list[Text]:
    """Return the visible, non-empty texts of a drawn figure."""
    return [
        t
        for t in fig.findobj(Text)
        if t.get_visible() and t.get_text().strip() and t.figure is fig
    ]


def clipped(fig) -> list[str]:
    """Return what of a figure is drawn outside it (1 px of slack).

    matplotlib's tight bounding box of the figure holds everything it
    draws: titles, labels, the tick labels inside the axes' limits,
    legends and figure texts. Where it leaves the figure, the texts that
    do are named.
    """
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    tight = fig.get_tightbbox(renderer).transformed(fig.dpi_scale_trans)
    box = fig.bbox
    if (
        tight.x0 >= box.x0 - 1
        and tight.y0 >= box.y0 - 1
        and tight.x1 <= box.x1 + 1
        and tight.y1 <= box.y1 + 1
    ):
        return []
    out = []
    for t in texts(fig):
        e = t.get_window_extent(renderer)
        if e.x0 < box.x0 - 1 or e.x1 > box.x1 + 1 or e.y1 > box.y1 + 1:
            out.append(t.get_text())
    return out or [f"something drawn at {tight} outside {box}"]


def points_under(fig, extent) -> int:
    """Return how many plotted line points lie inside ``extent`` (px)."""
    n = 0
    for ax in fig.axes:
        for line in ax.get_lines():
            xy = ax.transData.transform(np.asarray(line.get_xydata()))
            inside = (
                (xy[:, 0] >= extent.x0)
                & (xy[:, 0] <= extent.x1)
                & (xy[:, 1] >= extent.y0)
                & (xy[:, 1] <= extent.y1)
            )
            # A point outside its panel's y-range is not drawn there.
            panel = ax.bbox
            drawn = (xy[:, 1] >= panel.y0) & (xy[:, 1] <= panel.y1)
            n += int((inside & drawn).sum())
    return n


def texts_under(fig, extent, own=()) -> list[str]:
    """Return the texts, other than ``own``, that overlap ``extent``."""
    renderer = fig.canvas.get_renderer()
    out = []
    for t in texts(fig):
        if t in own:
            continue
        e = t.get_window_extent(renderer)
        if e.width and e.height and e.overlaps(extent):
            out.append(t.get_text())
    return out
