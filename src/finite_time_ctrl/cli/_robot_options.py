"""Options that say how to load a robot, shared by subcommands."""

from __future__ import annotations

import contextlib
import sys
import warnings


def add_robot_options(p) -> None:
    """Add ``--package-dir`` and ``--lenient`` to a subcommand's parser."""
    p.add_argument(
        "--package-dir",
        action="append",
        default=[],
        metavar="DIR|NAME=FOLDER",
        help="where package:// meshes are found (repeatable): a directory "
        "holding one folder per package, or NAME=FOLDER for a package "
        "installed under another name",
    )
    p.add_argument(
        "--lenient",
        action="store_true",
        help="load a URDF that fails a physics check, with a warning "
        "(strict=False of load_robot; the dynamics may be unphysical)",
    )
    p.add_argument(
        "--actuation",
        choices=("urdf", "all"),
        default=None,
        help="which joints have an actuator: those of the URDF's "
        "<transmission> elements when it has any (urdf), or every joint "
        "(all, for a file whose transmissions are incomplete); default: "
        "urdf, or the registry's choice for a robot known by name",
    )


def package_dirs(args) -> list:
    """Return the ``--package-dir`` values as load_robot takes them."""
    from .._packages import parse_package_option

    return [parse_package_option(text) for text in args.package_dir]


@contextlib.contextmanager
def printed_model_warnings(command: str):
    """Print each ModelWarning raised inside as one line on stderr.

    A :class:`~finite_time_ctrl.exceptions.ModelWarning` is a check waived
    by ``--lenient``, or failed by a link welded to the world.

    Args:
        command: The subcommand, for the messages.
    """
    from ..exceptions import ModelWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ModelWarning)
        yield
    for w in caught:
        if issubclass(w.category, ModelWarning):
            print(f"ftc {command}: warning: {w.message}", file=sys.stderr)
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)


def load_cli_robot(command: str, args, name_or_path, **options):
    """Load a robot with the options of :func:`add_robot_options`.

    Args:
        command: The subcommand, for the messages.
        args: The parsed arguments.
        name_or_path: What :func:`~finite_time_ctrl.load_robot` loads.
        **options: Further keyword arguments of ``load_robot``.
    """
    from ..loading import load_robot

    with printed_model_warnings(command):
        return load_robot(
            name_or_path,
            package_dirs=package_dirs(args),
            strict=not args.lenient,
            actuation=args.actuation,
            **options,
        )
