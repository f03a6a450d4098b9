"""The ``ftc`` command line: ``get_argument_parser()`` and ``main(argv)``.

Each subcommand lives in its own module with ``add_parser(subparsers)``
registering it and setting ``func``; optional heavy imports stay inside the
subcommand. Importing this module costs little (the package imports its
names on first use), and :func:`main` handles Ctrl-C, SIGTERM and a closed
pipe from its first instruction, the subcommands' imports included.
"""

from __future__ import annotations

import importlib
import os
import signal
import sys

from .._critical import critical
from ._signals import Terminated, handled

#: The subcommand modules, in ``--help`` order.
_SUBCOMMANDS = (
    "compare",
    "design",
    "doctor",
    "paper",
    "robots",
    "study",
    "track",
    "view",
)


def get_argument_parser():
    """Return the parser of ``ftc`` and all its subcommands.

    Returns:
        An ``argparse.ArgumentParser``.
    """
    import argparse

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
    for name in _SUBCOMMANDS:
        importlib.import_module(f".{name}", __name__).add_parser(sub)
    return parser


def main(argv=None) -> int:
    """Run ``ftc``; return the exit status (0 on success).

    Errors of this library and of the file system (a missing file, an
    output path that is a file) are printed as one line on stderr with
    exit status 2, and so is a missing optional package (with the command
    that installs it). Ctrl-C and SIGTERM, from the first instruction on,
    are one line too (exit status 130 and 143); a reader that closes the
    pipe (``ftc ... | head -1``) ends the run quietly (exit status 141, as
    a process killed by SIGPIPE). Any other exception is a bug: one line
    says so and where to report it, exit status 1; ``ftc --debug ...``
    also prints its traceback.
    """
    command = "ftc"
    debug = argv is not None and "--debug" in argv
    try:
        with handled(), _one_line_warnings() as shown:
            # Building the parser imports the library (NumPy, Pinocchio):
            # a C extension's import turns a Ctrl-C landing inside it into
            # an ImportError ("Importing the numpy C-extensions failed").
            # Held until the imports are done, it is delivered as the
            # interrupt it is.
            with critical():
                parser = get_argument_parser()
            args = parser.parse_args(argv)
            command, debug = f"ftc {args.command}", args.debug
            shown.command = command
            return _run(args)
    except KeyboardInterrupt as err:
        terminated = isinstance(err, Terminated)
        what = "terminated (SIGTERM)" if terminated else "interrupted"
        detail = f": {err}" if str(err) else ""
        print(f"{command}: {what}{detail}", file=sys.stderr)
        return 128 + (signal.SIGTERM if terminated else signal.SIGINT)
    except BrokenPipeError:
        return _closed_pipe()
    except Exception as err:
        from .._optional import missing_package

        missing = missing_package(err)
        if missing is not None:
            print(f"{command}: error: {missing}", file=sys.stderr)
            return 2
        if debug:
            import traceback

            traceback.print_exc()
        what = " ".join(str(err).split())
        report = (
            "This is a bug in finite_time_ctrl; please report it with the "
            f"command line and the traceback of `ftc --debug "
            f"{command[4:] or 'COMMAND'} ...` (README, Contributing)"
        )
        print(
            f"{command}: internal error: {type(err).__name__}: "
            f"{what}. {report}",
            file=sys.stderr,
        )
        return 1


def _run(args) -> int:
    """Run the subcommand; a library or file-system error is exit 2.

    Long jobs off a terminal print a progress line every few seconds
    while it runs (:data:`finite_time_ctrl.progress.LINES`).
    """
    from .. import progress
    from ..exceptions import FiniteTimeCtrlError

    progress.LINES = True
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:
        raise
    except (FiniteTimeCtrlError, OSError) as err:
        print(f"ftc {args.command}: error: {err}", file=sys.stderr)
        return 2
    finally:
        progress.LINES = False


def _closed_pipe() -> int:
    """End quietly after the reader of stdout went away.

    What is still buffered for stdout cannot be written; stdout is pointed
    at ``/dev/null`` so that the interpreter's flush at exit does not
    report the broken pipe a second time.
    """
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass
    return 128 + signal.SIGPIPE


class _one_line_warnings:
    """Print this library's warnings as ``ftc COMMAND: warning: ...``.

    The same line wherever the warning comes from (the engine's notice in
    ``ftc paper`` as in ``ftc track``), without the file and source line
    Python's own display adds, and each time it is raised: they are
    messages to the user of the command, never errors or hidden (whatever
    filters the process set). Other warnings keep Python's display.
    """

    command = "ftc"

    def __enter__(self):
        import warnings

        from ..exceptions import WARNINGS

        self._saved = warnings.catch_warnings()
        self._saved.__enter__()
        for category in WARNINGS:
            warnings.simplefilter("always", category)
        self.old = warnings.showwarning
        warnings.showwarning = self._show
        return self

    def _show(self, message, category, filename, lineno, file=None, line=None):
        from ..exceptions import WARNINGS

        if issubclass(category, WARNINGS):
            print(f"{self.command}: warning: {message}", file=sys.stderr)
        else:
            self.old(message, category, filename, lineno, file, line)

    def __exit__(self, *exc):
        self._saved.__exit__(*exc)
