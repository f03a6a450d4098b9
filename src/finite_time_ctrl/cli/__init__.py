"""The ``ftc`` command line: ``get_argument_parser()`` and ``main(argv)``.

Each subcommand lives in its own module with ``add_parser(subparsers)``
registering it and setting ``func``; optional heavy imports stay inside the
subcommand.
"""

from __future__ import annotations

import argparse
import sys

from ..exceptions import FiniteTimeCtrlError
from . import paper as _paper
from . import robots as _robots
from . import study as _study
from . import track as _track
from . import view as _view

_SUBCOMMANDS = (_paper, _robots, _study, _track, _view)


def get_argument_parser() -> argparse.ArgumentParser:
    """Return the parser of ``ftc`` and all its subcommands."""
    parser = argparse.ArgumentParser(
        prog="ftc",
        description=(
            "Finite-time trajectory tracking of robot manipulators "
            "(Su & Zheng 2011) on Pinocchio."
        ),
    )
    parser.add_argument(
        "--debug",
        action="store_true",
        help="print the traceback of an unexpected internal error",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for module in _SUBCOMMANDS:
        module.add_parser(sub)
    return parser


def main(argv=None) -> int:
    """Run ``ftc``; return the exit status (0 on success).

    Errors of this library and of the file system (a missing file, an
    output path that is a file) are printed as one line on stderr with
    exit status 2. Any other exception is a bug: one line says so and
    where to report it, exit status 1; ``ftc --debug ...`` also prints
    its traceback.
    """
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (FiniteTimeCtrlError, OSError) as err:
        print(f"ftc {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"ftc {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as err:
        if args.debug:
            import traceback

            traceback.print_exc()
        what = " ".join(str(err).split())
        report = (
            "This is a bug in finite_time_ctrl; please report it with the "
            f"command line and the traceback of `ftc --debug {args.command} "
            "...` (README, Contributing)"
        )
        print(
            f"ftc {args.command}: internal error: {type(err).__name__}: "
            f"{what}. {report}",
            file=sys.stderr,
        )
        return 1
