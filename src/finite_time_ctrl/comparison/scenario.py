"""A scenario of a comparison: the real conditions every controller meets."""

from __future__ import annotations

import functools
import numbers
import re
from dataclasses import dataclass, field

from ..disturbances import KINDS
from ..exceptions import SettingError
from ..study import Condition, Factor
from ..study.conditions import torque_disturbance

#: Name of a scenario: it names rows and figure files.
NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_-]{0,63}$")
#: The condition a scenario's ``disturbance`` table is run through.
DISTURBANCE = "torque_disturbance"
#: Settings of a ``disturbance`` table beside ``kind`` and ``amplitude``.
DISTURBANCE_SETTINGS = (
    "joints",
    "frequency",
    "phase",
    "start",
    "width",
    "every",
    "bandwidth",
    "components",
)


@dataclass(frozen=True)
class Scenario:
    """Conditions of a comparison, as study factors and a disturbance.

    Args:
        name: Letters, digits, ``_`` and ``-``, starting with a letter.
        factors: Study factor names of the ``plant.`` and ``condition.``
            kinds (``plant.mass_scale``, ``condition.velocity_noise``...,
            see docs/studies.md) to a number (every seed) or a
            distribution table such as ``{"uniform": (0.0, 1.0)}`` (drawn
            per Monte-Carlo seed).
        disturbance: ``None``, or the settings of a
            :class:`~finite_time_ctrl.disturbances.TorqueDisturbance`:
            ``kind``, ``amplitude`` [N m] and any of
            :data:`DISTURBANCE_SETTINGS` (e.g. ``joints``).
        description: One line saying what the scenario models.
        payload_frame: The frame ``plant.payload_mass`` sits at; ``None``
            (the default): the arm's tip,
            :func:`~finite_time_ctrl.tip_frame.tip_frame`.
        stages: Stages of the loop by kind, as
            :mod:`~finite_time_ctrl.stage_specs` reads them (built in or
            from another package), e.g. ``{"sensor": [{"name": "encoders",
            "counts": 4096}]}``: the sensors, estimator and actuators every
            controller meets in this scenario.

    Raises:
        SettingError: If the name, a factor or the disturbance is
            invalid; the message names the scenario.
    """

    name: str
    factors: dict = field(default_factory=dict)
    disturbance: dict | None = None
    description: str = ""
    payload_frame: str | None = None
    stages: dict = field(default_factory=dict)

    def __post_init__(self):
        """Check the name, the factors and the disturbance's keys."""
        if not (isinstance(self.name, str) and NAME.match(self.name)):
            raise SettingError(
                f"a scenario name is letters, digits, '_' and '-', starting "
                f"with a letter (at most 64); got {self.name!r}"
            )
        if not isinstance(self.factors, dict):
            raise SettingError(
                f"scenario {self.name!r}: factors must be a table of "
                f"factor = value; got {self.factors!r}"
            )
        # The disturbance first: the factors include its amplitude.
        if self.disturbance is not None:
            self._check_disturbance()
        self.study_factors()  # raises on a bad factor

    def _check_disturbance(self):
        d = self.disturbance
        where = f"scenario {self.name!r}: disturbance"
        if not isinstance(d, dict):
            raise SettingError(f"{where} must be a table; got {d!r}")
        if d.get("kind") not in KINDS:
            raise SettingError(
                f"{where}: kind must be one of {sorted(KINDS)}; got "
                f"{d.get('kind')!r}"
            )
        amplitude = d.get("amplitude")
        if isinstance(amplitude, bool) or not isinstance(
            amplitude, numbers.Real
        ):
            raise SettingError(
                f"{where}: amplitude must be a number [N m]; got {amplitude!r}"
            )
        unknown = sorted(set(d) - {"kind", "amplitude", *DISTURBANCE_SETTINGS})
        if unknown:
            raise SettingError(
                f"{where}: unknown settings {unknown}; it takes kind, "
                f"amplitude and {list(DISTURBANCE_SETTINGS)}"
            )

    def study_factors(self) -> tuple:
        """Return the scenario as study :class:`Factor` objects.

        Raises:
            SettingError: If a factor is invalid (naming the scenario).
        """
        out = []
        for name, law in self.factors.items():
            where = f"scenario {self.name!r}: factor {name!r}"
            if isinstance(law, dict) and "values" in law:
                raise SettingError(
                    f"{where}: a scenario is one point, not a grid; give a "
                    f"number, or a distribution (uniform, loguniform, "
                    f"normal) drawn per seed"
                )
            try:
                if isinstance(law, dict):
                    out.append(Factor(name, **law))
                else:
                    out.append(Factor(name, values=(law,)))
            except (SettingError, TypeError) as err:
                raise SettingError(f"{where}: {err}") from None
            if out[-1].target not in ("plant", "condition"):
                raise SettingError(
                    f"{where}: a scenario sets plant.* and condition.* "
                    f"factors (the conditions); gains, the reference and "
                    f"the initial state are the comparison's own"
                )
        if self.disturbance is not None:
            out.append(
                Factor(
                    f"condition.{DISTURBANCE}",
                    values=(self.disturbance["amplitude"],),
                )
            )
        return tuple(out)

    def study_conditions(self) -> dict:
        """Return the study conditions the scenario's disturbance needs."""
        if self.disturbance is None:
            return {}
        options = {
            k: v for k, v in self.disturbance.items() if k != "amplitude"
        }
        build = functools.partial(torque_disturbance, **options)
        return {DISTURBANCE: Condition("disturbance", build)}

    def describe(self) -> dict:
        """Return the scenario as JSON-ready data."""
        out = {"name": self.name, "factors": dict(self.factors)}
        if self.disturbance is not None:
            out["disturbance"] = dict(self.disturbance)
        if self.description:
            out["description"] = self.description
        if self.payload_frame is not None:
            out["payload_frame"] = self.payload_frame
        if self.stages:
            out["stages"] = dict(self.stages)
        return out
