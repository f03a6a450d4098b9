"""A study: a robot, controllers, factors and seeds; its members.

A member is one rollout: a controller, a point of the design (the values
of the grid factors) and a Monte-Carlo seed (the draws of the distribution
factors). The study is plain data, cheap to pickle: workers rebuild the
robot from its load recipe, never from a pickled Pinocchio model.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from .. import registry
from ..exceptions import SettingError
from ..robot import Robot
from .conditions import BUILT_IN, Condition
from .factor import Factor

#: Reference kinds and the parameters each takes (``trajectory.<name>``).
TRAJECTORY_PARAMETERS = {
    "quintic": ("start", "offset", "duration"),
    "sinusoid": ("center", "amplitude", "frequency", "phase"),
    "paper": (),
}
#: Plant parameters a factor may set (``plant.<name>``).
PLANT_PARAMETERS = (
    "payload_mass",
    "mass_scale",
    "viscous_friction",
    "coulomb_friction",
)


@dataclass(frozen=True)
class Study:
    """What to run: the members, the horizon and how to batch them.

    Args:
        robot: A name or URDF path for :func:`~finite_time_ctrl.load_robot`
            (with ``robot_options``), a :class:`~finite_time_ctrl.Robot`
            made by ``load_robot`` (kept as its ``recipe``: that is what
            workers receive), or such a recipe, a picklable callable
            returning the Robot.
        controllers: Controller CLI names (``ftc track --controller``) to
            their base gains; gain factors override them per member.
        factors: The :class:`Factor` objects.
        trajectory: ``{"kind": "quintic" | "sinusoid" | "paper", ...}``
            with the parameters of :data:`TRAJECTORY_PARAMETERS`; a start
            or centre of ``"mid"`` (the default) is mid-range of the
            position limits.
        t_final: Horizon [s], a positive multiple of ``dt``.
        dt: Control period [s].
        seeds: Monte-Carlo seeds per point, an integer >= 1.
        samples: ``None`` for a grid design (every combination of the grid
            factors), or the number of points of a random design (each grid
            factor drawn uniformly among its values).
        seed: Entropy of every draw; the same study draws the same values.
        initial_offset: ``q0 = q_d(0) + initial_offset`` on every joint
            [rad] unless the factor ``initial.offset`` sets it.
        robot_options: Keyword arguments of ``load_robot``.
        saturate: Clip torques to the URDF effort limits (as
            ``simulate(saturate=True)``); adds ``saturation_fraction``.
        payload_frame: The frame ``plant.payload_mass`` sits at (a link,
            joint or any frame of the model); ``None``: the arm's tip,
            :func:`~finite_time_ctrl.tip_frame.tip_frame`.
        conditions: Real-condition options by name, beside the built-in
            ones (:data:`~finite_time_ctrl.study.conditions.BUILT_IN`): a
            :class:`~finite_time_ctrl.study.Condition` whose stage the
            factor ``condition.<name>`` parameterises.
        stages: Stages every member's loop has, by kind, named as
            :mod:`~finite_time_ctrl.stage_specs` reads them (built in or
            from another package): ``{"sensor": [{"name": "encoders",
            "counts": 4096}], "estimator": ..., "actuator": [...],
            "disturbance": [...]}``. Condition factors add theirs after
            these.
        name: A label for the outputs.

    Raises:
        SettingError: If a controller, gain, trajectory kind or parameter,
            plant parameter or condition is unknown, a number is out of
            range, or ``t_final`` is not a multiple of ``dt``.
    """

    robot: object
    controllers: dict
    factors: tuple = ()
    trajectory: dict = field(default_factory=lambda: {"kind": "quintic"})
    t_final: float = 1.0
    dt: float = 1e-3
    seeds: int = 1
    samples: int | None = None
    seed: int = 0
    initial_offset: float = 0.0
    robot_options: dict = field(default_factory=dict)
    saturate: bool = False
    payload_frame: str | None = None
    conditions: dict = field(default_factory=dict)
    stages: dict = field(default_factory=dict)
    name: str = "study"

    def __post_init__(self):
        """Check everything that does not need the robot."""
        robot = self.robot
        if isinstance(robot, Robot):
            if robot.recipe is None:
                raise SettingError(
                    f"the study's robot {robot.name!r} has no load recipe, "
                    "so workers cannot rebuild it; load it with "
                    "finite_time_ctrl.load_robot(name_or_urdf) or pass the "
                    "name or path itself"
                )
            # What ships to the workers: the recipe, never the model.
            object.__setattr__(self, "robot", robot.recipe)
        elif not (isinstance(robot, str) or callable(robot)):
            raise SettingError(
                f"robot must be a name, a URDF path, a Robot from "
                f"load_robot or its recipe; got {type(robot).__name__}"
            )
        factors = tuple(self.factors)
        for f in factors:
            if not isinstance(f, Factor):
                raise SettingError(
                    f"factors must be finite_time_ctrl.study.Factor; got "
                    f"{type(f).__name__}"
                )
        names = [f.name for f in factors]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise SettingError(f"factors named twice: {sorted(dup)}")
        object.__setattr__(self, "factors", factors)
        self._check_controllers()
        self._check_stages()
        self._check_trajectory()
        for f in factors:
            self._check_factor(f)
        for name, value in (("t_final", self.t_final), ("dt", self.dt)):
            if not _positive(value):
                raise SettingError(
                    f"{name} must be a finite number > 0 [s]; got "
                    f"{name}={value!r}"
                )
        ratio = self.t_final / self.dt
        if abs(round(ratio) - ratio) > 1e-9 * ratio or round(ratio) < 1:
            raise SettingError(
                f"t_final must be a positive integer multiple of dt; got "
                f"t_final={self.t_final!r}, dt={self.dt!r}"
            )
        if self.payload_frame is not None and not (
            isinstance(self.payload_frame, str) and self.payload_frame
        ):
            raise SettingError(
                f"payload_frame must be the name of a frame of the robot "
                f"(None, or omitted in a spec: the arm's tip); got "
                f"{self.payload_frame!r}"
            )
        _count(self.seeds, "seeds")
        if self.samples is not None:
            _count(self.samples, "samples")
        if isinstance(self.seed, bool) or not isinstance(
            self.seed, numbers.Integral
        ):
            raise SettingError(f"seed must be an integer; got {self.seed!r}")
        if not (
            isinstance(self.initial_offset, numbers.Real)
            and math.isfinite(self.initial_offset)
        ):
            raise SettingError(
                f"initial_offset must be a finite number [rad]; got "
                f"{self.initial_offset!r}"
            )

    def _check_controllers(self):
        if not isinstance(self.controllers, dict) or not self.controllers:
            raise SettingError(
                "controllers must map at least one controller name to its "
                "gains, e.g. {'fidc': {'Kp': 50, 'Kd': 25, 'a1': 0.5}}"
            )
        for name, gains in self.controllers.items():
            registry.of("law").get(name)
            if not isinstance(gains, dict):
                raise SettingError(
                    f"the gains of {name!r} must be a table of name = "
                    f"value; got {gains!r}"
                )

    def _check_stages(self):
        from ..stage_specs import MANY

        if not isinstance(self.stages, dict):
            raise SettingError(
                f"stages must be a table of kind = stages; got {self.stages!r}"
            )
        unknown = sorted(set(self.stages) - set(MANY))
        if unknown:
            raise SettingError(
                f"stages has no kind {', '.join(map(repr, unknown))}; the "
                f"kinds are {', '.join(MANY)}"
            )

    def _check_trajectory(self):
        kind = self.trajectory.get("kind", "quintic")
        if kind not in TRAJECTORY_PARAMETERS:
            raise SettingError(
                f"trajectory kind must be one of "
                f"{sorted(TRAJECTORY_PARAMETERS)}; got {kind!r}"
            )
        for key in self.trajectory:
            if key != "kind" and key not in TRAJECTORY_PARAMETERS[kind]:
                raise SettingError(
                    f"a {kind} trajectory takes "
                    f"{list(TRAJECTORY_PARAMETERS[kind]) or 'no parameters'}"
                    f"; got {key!r}"
                )

    def _check_factor(self, f: Factor):
        param = f.parameter
        if f.target == "gain":
            for cname in self.controllers:
                cls = registry.of("law").get(cname)
                if param not in cls.gain_names:
                    raise SettingError(
                        f"factor {f.name!r}: {cls.label} has no gain "
                        f"{param!r} (its gains are {list(cls.gain_names)}); "
                        "sweep one controller's gains per study"
                    )
        elif f.target == "plant" and param not in PLANT_PARAMETERS:
            raise SettingError(
                f"factor {f.name!r}: plant parameters are "
                f"{list(PLANT_PARAMETERS)}; got {param!r}"
            )
        elif f.target == "trajectory":
            kind = self.trajectory.get("kind", "quintic")
            if param not in TRAJECTORY_PARAMETERS[kind]:
                raise SettingError(
                    f"factor {f.name!r}: a {kind} trajectory takes "
                    f"{list(TRAJECTORY_PARAMETERS[kind])}; got {param!r}"
                )
        elif f.target == "initial" and param != "offset":
            raise SettingError(
                f"factor {f.name!r}: the initial state takes 'offset'"
            )
        elif f.target == "condition":
            if not isinstance(self.condition(param), Condition):
                known = sorted({*BUILT_IN, *self.conditions})
                raise SettingError(
                    f"factor {f.name!r}: no condition {param!r} is built in "
                    f"or given to the study (conditions: {known})"
                )

    def condition(self, name: str):
        """Return the condition ``name``: the study's own, else built in."""
        return self.conditions.get(name, BUILT_IN.get(name))

    # ------------------------------------------------------------------
    @property
    def recipe(self):
        """The picklable callable that builds the nominal robot."""
        if callable(self.robot):
            return self.robot
        from ..loading import load_robot

        return functools.partial(load_robot, self.robot, **self.robot_options)

    @property
    def n_steps(self) -> int:
        """Control periods per rollout."""
        return round(self.t_final / self.dt)

    def plant_key(self, member: dict) -> tuple:
        """Return what a member's plant is made of: members sharing it batch.

        Args:
            member: A row of :meth:`members` as a dict.
        """
        return tuple(
            (f.name, member[f.name])
            for f in self.factors
            if f.target == "plant"
        )

    def members(self):
        """Return the members as a pandas DataFrame, one row each.

        Columns: ``member`` (0, 1, ...), ``controller`` (CLI name),
        ``point``, ``seed`` and one per factor. Distribution factors are
        drawn from ``default_rng([seed, point, s])``: every controller of
        a point and seed sees the same draws (common random numbers).
        """
        import pandas as pd

        grid = [f for f in self.factors if f.is_grid]
        draws = [f for f in self.factors if not f.is_grid]
        if self.samples is None:
            points = [
                dict(zip([f.name for f in grid], combo))
                for combo in itertools.product(*(f.values for f in grid))
            ]
        else:
            points = []
            for p in range(self.samples):
                rng = np.random.default_rng([self.seed, p, 0])
                points.append({f.name: f.draw(rng) for f in grid})
        rows = []
        for p, point in enumerate(points):
            for s in range(self.seeds):
                drawn = {}
                if draws:  # a generator costs about 1 ms: only when drawn
                    rng = np.random.default_rng([self.seed, p, s + 1])
                    drawn = {f.name: f.draw(rng) for f in draws}
                for cname in self.controllers:
                    rows.append(
                        {
                            "member": len(rows),
                            "controller": cname,
                            "point": p,
                            "seed": s,
                            **{
                                f.name: {**point, **drawn}[f.name]
                                for f in self.factors
                            },
                        }
                    )
        return pd.DataFrame(rows)

    def describe(self) -> dict:
        """Return the study as JSON-ready data (for the manifest)."""
        robot = self.robot
        if isinstance(robot, functools.partial):
            robot = {
                "recipe": f"{robot.func.__module__}.{robot.func.__name__}",
                "args": _plain(robot.args),
                "keywords": _plain(robot.keywords),
            }
        elif callable(robot):
            robot = {"recipe": repr(robot)}
        return {
            "name": self.name,
            "robot": robot,
            "robot_options": _plain(self.robot_options),
            "controllers": _plain(self.controllers),
            "factors": [f.describe() for f in self.factors],
            "trajectory": _plain(self.trajectory),
            "t_final": self.t_final,
            "dt": self.dt,
            "seeds": self.seeds,
            "samples": self.samples,
            "seed": self.seed,
            "initial_offset": self.initial_offset,
            "saturate": self.saturate,
            "payload_frame": self.payload_frame,
            "conditions": sorted(self.conditions),
            "stages": _plain(self.stages),
        }

    def fingerprint(self) -> str:
        """Return a hash of :meth:`describe`: same study, same hash."""
        text = json.dumps(self.describe(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _positive(x) -> bool:
    return (
        not isinstance(x, bool)
        and isinstance(x, numbers.Real)
        and math.isfinite(x)
        and x > 0
    )


def _count(x, name):
    if isinstance(x, bool) or not isinstance(x, numbers.Integral) or x < 1:
        raise SettingError(f"{name} must be an integer >= 1; got {x!r}")


def _plain(obj):
    """Return ``obj`` with arrays and tuples as lists (JSON-ready)."""
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [_plain(x) for x in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if obj is None or isinstance(obj, (str, int, float, bool)):
        return obj
    return repr(obj)
