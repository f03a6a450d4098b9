"""Options shared by subcommands, with their checks."""

from __future__ import annotations

import argparse
import math

#: Figure formats of ``--format``.
FORMATS = ("png", "pdf", "svg")
#: Range of ``--dpi`` [dots per inch].
DPI_RANGE = (10.0, 1200.0)


def _dpi(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    lo, hi = DPI_RANGE
    if not (lo <= value <= hi):
        raise argparse.ArgumentTypeError(
            f"must be a number in [{lo:g}, {hi:g}]; got {text!r}"
        )
    return value


def add_figure_options(p, dpi: float = 110.0) -> None:
    """Add ``--format`` and ``--dpi`` to a subcommand's parser."""
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="png",
        help="figure file format (default png)",
    )
    p.add_argument(
        "--dpi",
        type=_dpi,
        default=dpi,
        help=f"resolution of PNG figures [dots per inch] (default {dpi:g})",
    )
