"""Options shared by subcommands, with their checks."""

from __future__ import annotations

import argparse
import math

#: Figure formats of ``--format``.
FORMATS = ("png", "pdf", "svg")
#: Range of ``--dpi`` [dots per inch].
DPI_RANGE = (10.0, 1200.0)


def positive_int(text: str, hint: str = "") -> int:
    """Read an option that is an integer >= 1 (argparse ``type``)."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(
            f"must be an integer >= 1{hint}; got {text!r}"
        )
    return value


def positive_float(text: str) -> float:
    """Read an option that is a finite number > 0 (argparse ``type``)."""
    value = _float(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(
            f"must be a finite number > 0; got {text!r}"
        )
    return value


def finite_float(text: str) -> float:
    """Read an option that is a finite number (argparse ``type``)."""
    value = _float(text)
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(
            f"must be a finite number; got {text!r}"
        )
    return value


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


def add_tracking_options(p) -> None:
    """Add the locked joints, the sinusoid and the initial error.

    ``ftc track`` and ``ftc design`` build the same reference about the
    centre configuration and the same start from these.
    """
    p.add_argument(
        "--lock",
        action="append",
        default=[],
        metavar="JOINT",
        help="lock a joint at its neutral value (repeatable)",
    )
    p.add_argument(
        "--amplitude",
        default="0.3",
        help="sinusoid amplitude per joint [rad] (default 0.3)",
    )
    p.add_argument(
        "--frequency",
        default="2.0",
        help="sinusoid frequency per joint [rad/s] (default 2)",
    )
    p.add_argument(
        "--initial-offset",
        type=float,  # checked where it is used, naming the option
        default=0.1,
        help="initial position error on every joint [rad] (default 0.1)",
    )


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


def port_number(text: str) -> int:
    """Parse a TCP port, 0 to 65535 (argparse reports the error)."""
    import argparse

    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(
            f"must be an integer in [0, 65535] (0: any free port); got "
            f"{text!r}"
        )
    return value
