"""The controller of ``ftc track``: its law, then its gains.

The gains are the law's defaults for the robot, then a gains file (TOML
or JSON), then the options, each given as a number (all joints) or a
comma list of nv numbers.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from ._reference import numbers


def add_controller_options(p, controllers) -> None:
    """Add ``--controller``, ``--gains FILE`` and one option per gain name."""
    p.add_argument("--controller", choices=list(controllers), default="fidc")
    p.add_argument(
        "--gains", type=Path, default=None, help="TOML or JSON file of gains"
    )
    for name in _gain_names(controllers):
        p.add_argument(
            f"--{name.lower()}",
            dest=f"gain_{name}",
            default=None,
            metavar="X[,X...]",
            help=f"gain {name}",
        )


def gains_help(controllers) -> str:
    """Return the lines that list each controller's default gains."""
    lines = [
        "default gains (per joint, overridable by --gains FILE, then "
        "by options):"
    ]
    for name, cls in controllers.items():
        lines.append(f"  {name:<5} {cls.gain_help}")
    return "\n".join(lines)


def build_controller(args, robot, q_start):
    """Build the chosen controller: defaults, then the file, then options.

    Raises:
        GainError: If a gain is not one of the law's, or not a finite
            number or list of them.
        FileNotFoundError: If the gains file does not exist.
    """
    from ..controllers import controller_class
    from ..exceptions import GainError

    cls = controller_class(args.controller)
    gains = cls.default_gains_for(robot, q_start)
    given = read_gains(args.gains) if args.gains else {}
    for name in cls.gain_names:
        value = getattr(args, f"gain_{name}", None)
        if value is not None:
            given[name] = numbers(value, f"--{name.lower()}", GainError)
    passed = sorted(
        name
        for name in vars(args)
        if name.startswith("gain_")
        and getattr(args, name) is not None
        and name[5:] not in cls.gain_names
    )
    unknown = sorted(set(given) - set(cls.gain_names)) + [
        n[5:] for n in passed
    ]
    if unknown:
        raise GainError(
            f"{', '.join(unknown)} not a gain of {args.controller}; its "
            f"gains are {', '.join(cls.gain_names)}"
        )
    gains.update(given)
    if getattr(cls, "takes_dt", False):  # a sampled-data law: its period
        gains["dt"] = args.dt
    return cls(robot, **gains)


def read_gains(path: Path) -> dict:
    """Return the gains of a TOML or JSON file, each number(s) checked.

    The file is read as every file a user writes is
    (:func:`finite_time_ctrl._user_files.read_text`: at most 1 MiB of
    UTF-8); a table of gains is a few hundred bytes.

    Raises:
        FileNotFoundError: If there is no such file.
        GainError: If the file is too large, not UTF-8, not valid TOML or
            JSON (nesting too deep included), not a table, or a gain is not
            a finite number or a flat list of them.
    """
    from .._user_files import read_text, tomllib
    from ..exceptions import GainError

    text = read_text(path, "gains file", GainError)
    kind = "TOML" if path.suffix.lower() == ".toml" else "JSON"
    try:
        data = tomllib.loads(text) if kind == "TOML" else json.loads(text)
    except (ValueError, RecursionError) as err:
        # JSONDecodeError and TOMLDecodeError are ValueErrors; a deeply
        # nested document exhausts the recursion.
        why = "nested too deeply" if isinstance(err, RecursionError) else err
        raise GainError(f"{path}: not valid {kind}: {why}") from None
    if not isinstance(data, dict):
        raise GainError(
            f"{path}: expected a table of gains, e.g. "
            f'{{"Kp": [50, 40], "a1": 0.5}}; got a {type(data).__name__}'
        )
    return {
        str(k): _gain_value(v, f"{path}: gain {k!r}") for k, v in data.items()
    }


def _gain_names(controllers) -> list[str]:
    """Return every gain name of the registered controllers, sorted."""
    names = set()
    for cls in controllers.values():
        names.update(cls.gain_names)
    return sorted(names, key=str.lower)


def _gain_value(value, where):
    """Return a gain from a file: a finite number or a flat list of them."""
    from ..exceptions import GainError

    def number(x):
        return (
            isinstance(x, (int, float))
            and not isinstance(x, bool)
            and math.isfinite(x)
        )

    if number(value):
        return float(value)
    if isinstance(value, list) and value and all(number(x) for x in value):
        return [float(x) for x in value]
    shown = repr(value)
    shown = shown if len(shown) <= 60 else shown[:57] + "..."
    raise GainError(
        f"{where} must be a finite number or a list of finite numbers; "
        f"got {shown}"
    )
