"""A named factor of a study: the values, or the distribution, it takes."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..exceptions import SettingError

#: Where a factor's value goes, by the prefix of its name.
TARGETS = {
    "gain": "a gain of every controller of the study, e.g. gain.Kp",
    "plant": "a plant parameter: plant.payload_mass [kg], "
    "plant.mass_scale [-], plant.viscous_friction [N m s/rad], "
    "plant.coulomb_friction [N m]",
    "trajectory": "a parameter of the reference, e.g. trajectory.duration",
    "initial": "initial.offset, q0 = q_d(0) + offset [rad] on every joint",
    "condition": "a real-condition option of the loop, built by a "
    "registered wrapper (finite_time_ctrl.study.register_condition)",
}

#: The distributions a factor may be drawn from, and their parameters.
DISTRIBUTIONS = {
    "uniform": "(low, high)",
    "loguniform": "(low, high), 0 < low",
    "normal": "(mean, std), std >= 0",
}


@dataclass(frozen=True)
class Factor:
    """One named input of a study, swept on a grid or drawn at random.

    Give exactly one of ``values`` (a grid: the study crosses them with
    the other grid factors, or samples among them in a random design) and
    a distribution (drawn anew for every member: Monte-Carlo uncertainty
    such as an unknown payload, reproducible from the study's seed).

    Args:
        name: ``<target>.<parameter>``; the targets are the keys of
            :data:`TARGETS`: ``gain.a1``, ``plant.payload_mass``,
            ``trajectory.duration``, ``initial.offset``,
            ``condition.<name>``.
        values: The grid, a non-empty sequence of finite real numbers.
        uniform: ``(low, high)``, low < high.
        loguniform: ``(low, high)``, 0 < low < high.
        normal: ``(mean, std)``, std >= 0.

    Raises:
        SettingError: If the name has no known target, neither or several
            of the four are given, or a number is not finite or out of its
            range; the message names the factor and the value.
    """

    name: str
    values: tuple | None = None
    uniform: tuple | None = None
    loguniform: tuple | None = None
    normal: tuple | None = None

    def __post_init__(self):
        """Check the name and the one law of the factor."""
        target, _, param = str(self.name).partition(".")
        if target not in TARGETS or not param:
            known = "; ".join(f"{k}: {v}" for k, v in TARGETS.items())
            raise SettingError(
                f"factor {self.name!r} must be named <target>.<parameter> "
                f"with a target among: {known}"
            )
        given = [
            k
            for k in ("values", "uniform", "loguniform", "normal")
            if getattr(self, k) is not None
        ]
        if len(given) != 1:
            raise SettingError(
                f"factor {self.name!r} needs exactly one of values, "
                f"uniform, loguniform, normal; got {given or 'none'}"
            )
        law = given[0]
        numbers_ = tuple(
            _number(x, self.name, law) for x in getattr(self, law)
        )
        object.__setattr__(self, law, numbers_)
        if law == "values":
            if not numbers_:
                raise SettingError(f"factor {self.name!r} has no values")
            return
        if len(numbers_) != 2:
            raise SettingError(
                f"factor {self.name!r}: {law} takes two numbers "
                f"{DISTRIBUTIONS[law]}; got {list(numbers_)}"
            )
        a, b = numbers_
        bad = {
            "uniform": not a < b,
            "loguniform": not 0 < a < b,
            "normal": not b >= 0,
        }[law]
        if bad:
            raise SettingError(
                f"factor {self.name!r}: {law} must be {DISTRIBUTIONS[law]}"
                f"{', low < high' if law != 'normal' else ''}; got "
                f"{list(numbers_)}"
            )

    @property
    def target(self) -> str:
        """The part of the name before the dot, e.g. ``"gain"``."""
        return self.name.partition(".")[0]

    @property
    def parameter(self) -> str:
        """The part of the name after the dot, e.g. ``"a1"``."""
        return self.name.partition(".")[2]

    @property
    def is_grid(self) -> bool:
        """Whether the factor is a grid of values (not a distribution)."""
        return self.values is not None

    def draw(self, rng: np.random.Generator) -> float:
        """Return one value drawn from the factor's law (a grid: uniformly).

        Args:
            rng: The generator to draw from.
        """
        if self.values is not None:
            return float(self.values[rng.integers(len(self.values))])
        if self.uniform is not None:
            return float(rng.uniform(*self.uniform))
        if self.loguniform is not None:
            lo, hi = np.log(self.loguniform)
            return float(np.exp(rng.uniform(lo, hi)))
        mean, std = self.normal
        return float(rng.normal(mean, std))

    def describe(self) -> dict:
        """Return the factor as plain data (its name and its law)."""
        for law in ("values", "uniform", "loguniform", "normal"):
            if getattr(self, law) is not None:
                return {"name": self.name, law: list(getattr(self, law))}
        raise AssertionError("unreachable: __post_init__ checked the law")


def _number(x, name, law) -> float:
    if (
        isinstance(x, bool)
        or not isinstance(x, numbers.Real)
        or not math.isfinite(x)
    ):
        raise SettingError(
            f"factor {name!r}: {law} must be finite real numbers; got {x!r}"
        )
    return float(x)
