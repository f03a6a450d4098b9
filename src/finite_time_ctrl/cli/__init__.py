"""The ``ftc`` command line: ``get_argument_parser()`` and ``main(argv)``.

Each subcommand lives in its own module with ``add_parser(subparsers)``
registering it and setting ``func``; optional heavy imports stay inside the
subcommand.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from ..exceptions import FiniteTimeCtrlError
from . import compare as _compare
from . import design as _design
from . import paper as _paper
from . import robots as _robots
from . import study as _study
from . import track as _track
from . import view as _view

_SUBCOMMANDS = (
    _compare,
    _design,
    _paper,
    _robots,
    _study,
    _track,
    _view,
)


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
        with _sigterm_interrupts():
            return int(args.func(args) or 0)
    except (FiniteTimeCtrlError, OSError) as err:
        print(f"ftc {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as err:
        terminated = isinstance(err, Terminated)
        what = "terminated (SIGTERM)" if terminated else "interrupted"
        detail = f": {err}" if str(err) else ""
        print(f"ftc {args.command}: {what}{detail}", file=sys.stderr)
        return 128 + (signal.SIGTERM if terminated else signal.SIGINT)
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


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that outputs are left consistent."""


class _sigterm_interrupts:
    """While running a subcommand, SIGTERM raises :class:`Terminated`.

    Its default action would end the process at once, between any two
    writes; as an exception it unwinds like Ctrl-C, through the cleanup of
    :class:`~finite_time_ctrl.outputs.OutputDir`. Only in the main thread
    (where Python runs signal handlers); the old handler is restored.
    """

    def __enter__(self):
        self.old = None
        if threading.current_thread() is threading.main_thread():
            self.old = signal.signal(signal.SIGTERM, _raise_terminated)
            self.old_alarm = signal.signal(signal.SIGALRM, _raise_dropped)
            self.old_hook = sys.unraisablehook
            sys.unraisablehook = _redeliver_interrupts(self.old_hook)

    def __exit__(self, *exc):
        if self.old is not None:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            signal.signal(signal.SIGTERM, self.old)
            signal.signal(signal.SIGALRM, self.old_alarm)
            sys.unraisablehook = self.old_hook
            _DROPPED.clear()


def _raise_terminated(signum, frame):
    raise Terminated()


#: Interrupts a finalizer dropped, raised again by the SIGALRM handler.
_DROPPED: list = []


def _raise_dropped(signum, frame):
    if _DROPPED:
        raise _DROPPED.pop()


def _redeliver_interrupts(hook):
    """Return an unraisable hook that raises a dropped interrupt again.

    A signal whose handler raises while Python runs a finalizer (a weakref
    callback, a ``__del__``) has its exception dropped: CPython prints it
    as "Exception ignored" and carries on as if no signal came. The
    exception is kept and raised again 5 ms later by a SIGALRM handler,
    outside the finalizer; other unraisable exceptions go to ``hook``.
    """

    def unraisable(info):
        if isinstance(info.exc_value, KeyboardInterrupt):
            _DROPPED.append(info.exc_value)
            signal.setitimer(signal.ITIMER_REAL, 0.005)
            return
        hook(info)

    return unraisable
