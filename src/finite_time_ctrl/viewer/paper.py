"""Pages of the paper's comparison: one per controller, and all four."""

from __future__ import annotations

import re
from pathlib import Path

from ..robot import Robot
from . import _layout
from .html import export_html


def page_name(label: str) -> str:
    """Return the file name of ``label``'s page: ``CFPD+`` -> ``CFPD+.html``.

    Characters other than letters, digits, ``+``, ``-``, ``_`` and ``.``
    become ``_``.
    """
    return re.sub(r"[^A-Za-z0-9+\-_.]", "_", label) + ".html"


def export_paper_html(
    rollouts,
    directory,
    *,
    robot: Robot | None = None,
    fps: float = 30.0,
    echo=None,
) -> dict[str, Path]:
    """Write one page per rollout and ``all.html`` with all side by side.

    Args:
        rollouts: ``{label: Rollout}`` (e.g. ``"FIDC"``, ``"IDC"``,
            ``"CTSM"``, ``"CFPD+"``), or a sequence of rollouts.
        directory: Where to write; made if missing.
        robot: The robot simulated; the bundled ``paper_2dof`` if omitted.
        fps: Animation frames per second.
        echo: Called with one line per page written (e.g. ``print``).

    Returns:
        ``{label: path}``, with ``"all"`` for the side-by-side page.

    Raises:
        ShapeError: If a rollout does not match the robot.
    """
    from ..loading import load_robot

    robot = robot or load_robot("paper_2dof")
    named = _layout.as_rollout_dict(rollouts)
    directory = Path(directory)
    written = {}
    for label, r in named.items():
        written[label] = export_html(
            robot,
            {label: r},
            directory / page_name(label),
            fps=fps,
            title=f"{label} on {robot.name}",
        )
    if len(named) > 1:
        written["all"] = export_html(
            robot,
            named,
            directory / "all.html",
            fps=fps,
            title=f"{' vs '.join(named)} on {robot.name}",
        )
    if echo is not None:
        for label, path in written.items():
            size = path.stat().st_size / 1e6
            echo(f"wrote {path} ({size:.2f} MB): open it in a browser")
    return written
