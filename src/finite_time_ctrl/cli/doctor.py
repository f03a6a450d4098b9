"""``ftc doctor``: what this installation can run, and why not.

``pip install .`` compiles the engine quietly (pip shows a build's output
only with ``-v``), so whether it was built, against which Pinocchio, and
why not is asked here rather than guessed from a run's speed.
"""

from __future__ import annotations

import json
import sys


def add_parser(sub) -> None:
    """Register ``ftc doctor``."""
    p = sub.add_parser(
        "doctor",
        help="say whether the compiled engine and optional packages work",
        description=(
            "Print the versions of finite_time_ctrl, Python and pin, "
            "whether the compiled engine was built and against which pin, "
            "why it cannot run if it cannot, and which optional packages "
            "are installed (with the command that installs the others). "
            "Exit status 0 if the engine runs, 1 if rollouts fall back to "
            "NumPy."
        ),
    )
    p.add_argument(
        "--json", action="store_true", help="print JSON instead of text"
    )
    p.set_defaults(func=run)


def report() -> dict:
    """Return what :func:`run` prints, as JSON-ready data."""
    import importlib.metadata as metadata
    import importlib.util

    from .. import engine
    from .._optional import OPTIONAL, install_command
    from .._version import __version__

    try:
        pin_version = metadata.version("pin")
    except metadata.PackageNotFoundError:
        pin_version = None
    built_info = engine.build_info()
    built, built_against = built_info["built"], built_info["pin"]
    optional = {}
    for package in OPTIONAL:
        found = importlib.util.find_spec(package) is not None
        optional[package] = {
            "installed": found,
            "install": None if found else install_command(package),
        }
    return {
        "finite_time_ctrl": __version__,
        "python": sys.version.split()[0],
        "pin": pin_version,
        "engine": {
            "built": built,
            "built_against_pin": built_against,
            "runs": engine.available(),
            "why_not": engine.why_unavailable(),
        },
        "optional": optional,
    }


def run(args) -> int:
    """Print the report; 0 if the compiled engine runs here."""
    state = report()
    if args.json:
        print(json.dumps(state, indent=2))
        return 0 if state["engine"]["runs"] else 1
    eng = state["engine"]
    lines = [
        f"finite_time_ctrl {state['finite_time_ctrl']} on Python "
        f"{state['python']}, pin {state['pin']}",
    ]
    if eng["runs"]:
        lines.append(
            f"engine: built against pin {eng['built_against_pin']}, and "
            "runs: built-in laws on a PinocchioPlant run compiled"
        )
    else:
        lines.append(
            f"engine: does not run, rollouts use NumPy alone (slower, "
            f"same results): {eng['why_not']}"
        )
    for package, found in state["optional"].items():
        lines.append(
            f"{package}: "
            + ("installed" if found["installed"] else found["install"])
        )
    print("\n".join(lines))
    return 0 if eng["runs"] else 1
