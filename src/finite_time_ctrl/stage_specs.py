"""Stages given by name and parameters, as users write them.

The command line (``ftc track --sensor encoders:counts=4096``), study
specs and ``ftc compare`` scenario files (``sensor = [{name = "encoders",
counts = 4096}]``) name stages of the registries
(:mod:`finite_time_ctrl.registry`), built-in or from other packages. Here
such a description becomes the stage, on a robot, with every refusal
naming the stage, its parameters and the value.
"""

from __future__ import annotations

import inspect
import math
import re

from . import registry
from .exceptions import SettingError

#: The kinds a spec may name, and how many stages of each a loop has.
MANY = {
    "sensor": True,
    "estimator": False,
    "actuator": True,
    "disturbance": True,
}
_INTEGER = re.compile(r"^[+-]?\d+$")


def parse(text: str) -> dict:
    """Return the spec of ``NAME[:key=value[:key=value...]]``.

    A value is an integer, a number (``inf`` included), a comma list of
    numbers (one per joint), or else a word.

    Raises:
        SettingError: If the text is not of that form.
    """
    name, *pairs = str(text).split(":")
    if not re.match(r"^[A-Za-z_][A-Za-z0-9_.-]*$", name):
        raise SettingError(
            f"a stage is NAME[:key=value...], e.g. encoders:counts=4096; got "
            f"{text!r}"
        )
    spec = {"name": name}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.isidentifier():
            raise SettingError(
                f"in {text!r}: {pair!r} is not key=value (e.g. counts=4096)"
            )
        spec[key] = _value(value)
    return spec


def _value(text):
    if _INTEGER.match(text):
        return int(text)
    try:
        if "," in text:
            return [float(x) for x in text.split(",")]
        return float(text)
    except ValueError:
        return text


def build(kind: str, spec, robot):
    """Return the stage a spec names, built on ``robot``.

    Args:
        kind: ``"sensor"``, ``"estimator"``, ``"actuator"`` or
            ``"disturbance"``.
        spec: A name, or a table ``{"name": ..., parameter: value...}``.
        robot: The robot the stage acts on.

    Raises:
        SettingError: If the name is unknown (the known ones listed), a
            parameter is not one of the stage's (its parameters listed) or
            a value is out of range.
        PluginError: If a plugin of this kind failed to load.
    """
    if isinstance(spec, str):
        spec = {"name": spec}
    if not isinstance(spec, dict) or not isinstance(spec.get("name"), str):
        raise SettingError(
            f"a {kind} is a name or a table with a name, e.g. "
            f'{{name = "encoders", counts = 4096}}; got {spec!r}'
        )
    params = {k: v for k, v in spec.items() if k != "name"}
    cls = registry.of(kind).get(spec["name"])
    accepted = _parameters(cls)
    unknown = sorted(set(params) - set(accepted))
    if unknown:
        raise SettingError(
            f"{kind} {spec['name']!r} has no parameter "
            f"{', '.join(map(repr, unknown))}; its parameters are "
            f"{', '.join(accepted) or 'none'}"
        )
    for key, value in params.items():
        if isinstance(value, float) and math.isnan(value):
            raise SettingError(f"{kind} {spec['name']!r}: {key} is NaN")
    try:
        return cls(robot, **params)
    except TypeError as err:
        raise SettingError(f"{kind} {spec['name']!r}: {err}") from None


def build_all(kind: str, specs, robot) -> list:
    """Return the stages of a list of specs (one spec: a list of one).

    Raises:
        SettingError: As :func:`build`, or if several are given of a kind
            a loop has one of.
    """
    if specs is None:
        return []
    if isinstance(specs, (str, dict)):
        specs = [specs]
    stages = [build(kind, s, robot) for s in specs]
    if len(stages) > 1 and not MANY[kind]:
        raise SettingError(f"a loop has one {kind}; got {len(stages)}")
    return stages


def _parameters(cls) -> list[str]:
    """The keyword parameters of a stage's constructor, robot aside."""
    params = inspect.signature(cls.__init__).parameters
    return [
        name
        for name, p in list(params.items())[2:]
        if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
    ]


__all__ = ["build", "build_all", "parse"]
