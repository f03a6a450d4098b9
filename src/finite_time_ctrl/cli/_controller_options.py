"""The loop of ``ftc track``: its law, the law's gains, the other stages.

The gains are the law's defaults for the robot, then a gains file (TOML
or JSON), then ``--gain NAME=X`` options, each a number (all joints) or a
comma list of nv numbers.
"""

from __future__ import annotations

import inspect
import json
import math
from pathlib import Path

from ._reference import numbers


def add_controller_options(p) -> None:
    """Add ``--controller``, ``--gains FILE`` and ``--gain NAME=VALUE``.

    Gains are namespaced by the law chosen (``--gain Kp=50``), so two laws
    with gains of clashing names (``Kp`` and ``kp``, a gain named ``dt``)
    can never collide as options.
    """
    p.add_argument(
        "--controller",
        default="fidc",
        metavar="NAME",
        help="the control law, by name (listed below; default fidc)",
    )
    p.add_argument(
        "--gains", type=Path, default=None, help="TOML or JSON file of gains"
    )
    p.add_argument(
        "--gain",
        action="append",
        default=[],
        metavar="NAME=X[,X...]",
        help="one gain of the chosen law, e.g. --gain Kp=80 --gain "
        "Kd=30,20 (after --gains FILE); repeatable",
    )


def add_stage_options(p) -> None:
    """Add ``--sensor``, ``--estimator``, ``--actuator``, ``--disturbance``.

    Each names a stage (:mod:`finite_time_ctrl.stage_specs`), built in or
    from another package, as ``NAME[:key=value...]``.
    """
    p.add_argument(
        "--sensor",
        action="append",
        default=[],
        metavar="NAME[:k=v...]",
        help="a sensor stage, e.g. encoders:counts=4096:noise=1e-4; "
        "repeatable, applied in order (default: exact measurement)",
    )
    p.add_argument(
        "--estimator",
        default=None,
        metavar="NAME[:k=v...]",
        help="the estimator stage (default: the measurement itself)",
    )
    p.add_argument(
        "--actuator",
        action="append",
        default=[],
        metavar="NAME[:k=v...]",
        help="an actuator stage, e.g. torque_delay:periods=2; repeatable",
    )
    p.add_argument(
        "--disturbance",
        action="append",
        default=[],
        metavar="NAME[:k=v...]",
        help="a disturbance in the plant, e.g. torque:kind=step:amplitude=2; "
        "repeatable (their torques add)",
    )


def build_stages(args, robot) -> dict:
    """Return the stages the stage options name, by kind.

    Returns:
        ``{"sensor": [...], "estimator": stage or None, "actuator": [...],
        "disturbance": [...]}``.

    Raises:
        SettingError: If a stage or a parameter is unknown or invalid.
        PluginError: If a plugin of a kind named failed to load.
    """
    from .. import stage_specs

    def specs(values):
        return [stage_specs.parse(v) for v in values]

    estimator = stage_specs.build_all(
        "estimator",
        specs([] if args.estimator is None else [args.estimator]),
        robot,
    )
    return {
        "sensor": stage_specs.build_all("sensor", specs(args.sensor), robot),
        "estimator": estimator[0] if estimator else None,
        "actuator": stage_specs.build_all(
            "actuator", specs(args.actuator), robot
        ),
        "disturbance": stage_specs.build_all(
            "disturbance", specs(args.disturbance), robot
        ),
    }


def registry_help(kinds=("law", "sensor", "estimator", "actuator")) -> str:
    """Return the lines listing each kind's stages by name, for --help.

    Plugins that failed to load are named, not raised: a help text is
    shown whatever is installed.
    """
    from .. import registry

    lines = []
    for kind in kinds:
        reg = registry.of(kind)
        available = reg.available()
        if kind == "law":
            lines.append(
                "controllers and their default gains (per joint, overridable "
                "by --gains FILE, then --gain NAME=X):"
            )
            lines += [f"  {n:<6} {c.gain_help}" for n, c in available.items()]
        else:
            lines.append(f"{kind}s: {', '.join(available) or 'none'}")
        lines += [f"  (not loaded: {why})" for why in reg.problems()]
    return "\n".join(lines)


def build_controller(args, robot, q_start):
    """Build the chosen controller: defaults, then the file, then --gain.

    Raises:
        SettingError: If no controller has that name.
        PluginError: If a law plugin failed to load.
        GainError: If a gain is not one of the law's, or not a finite
            number or list of them.
        FileNotFoundError: If the gains file does not exist.
    """
    from .. import registry
    from ..exceptions import GainError

    cls = registry.of("law").get(args.controller)
    gains = cls.default_gains_for(robot, q_start)
    given = read_gains(args.gains) if args.gains else {}
    for item in args.gain:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise GainError(
                f"--gain takes NAME=X[,X...], e.g. --gain Kp=80; got {item!r}"
            )
        given[name] = numbers(value, f"--gain {name}", GainError)
    unknown = sorted(set(given) - set(cls.gain_names))
    if unknown:
        raise GainError(
            f"{', '.join(unknown)} not a gain of {args.controller}; its "
            f"gains are {', '.join(cls.gain_names)}"
        )
    gains.update(given)
    frame = getattr(args, "frame", None)
    if (
        frame is not None
        and "frame" in inspect.signature(cls.__init__).parameters
    ):
        gains["frame"] = frame  # a task-space law tracks --frame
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
