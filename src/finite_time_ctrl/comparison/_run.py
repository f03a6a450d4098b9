"""``compare``: every controller through every scenario, one tidy table."""

from __future__ import annotations

import numbers

import numpy as np

from .. import registry
from ..exceptions import SettingError
from ..robot import Robot
from ..study import METRICS, Study, run_study
from ..study.executors import resolve
from .builtin import SCENARIOS, scenarios_for
from .scenario import Scenario

#: The first columns of the table, in order; the metrics follow.
KEYS = ("scenario", "controller", "seed", "joint")


def compare(
    robot="paper_2dof",
    controllers=None,
    scenarios=None,
    *,
    seeds: int = 2,
    seed: int = 0,
    t_final: float = 2.0,
    dt: float = 1e-3,
    offset: float = 0.3,
    initial_offset: float = 0.05,
    saturate: bool = True,
    gains: dict | None = None,
    robot_options: dict | None = None,
    executor="in-process",
    progress=False,
    max_members: int | None = None,
):
    """Run controllers through scenarios; return one row per joint of each.

    Every controller tracks the same reference in every scenario: a
    quintic move of ``offset`` on every joint from mid-range over the
    first half of the horizon, then rest, starting ``initial_offset``
    off it. Each scenario is a :class:`~finite_time_ctrl.study.Study`
    (its conditions are study factors), run on ``executor`` over
    ``seeds`` Monte-Carlo seeds; every controller of one seed meets the
    same noise and draws (common random numbers), and the same ``seed``
    gives the same table.

    Args:
        robot: A name or URDF path for
            :func:`~finite_time_ctrl.load_robot` (with ``robot_options``),
            or a Robot it made.
        controllers: CLI names (``ftc track --controller``); ``None``:
            every registered controller that tracks the joint reference
            (a task-space law, ``tracks = "frame"``, is not compared).
        scenarios: Built-in scenario names
            (:data:`~finite_time_ctrl.comparison.SCENARIOS`, sized for the
            robot by :func:`~finite_time_ctrl.comparison.scenarios_for`)
            or :class:`~finite_time_ctrl.comparison.Scenario` objects
            (used as they are); ``None``: every built-in one.
        seeds: Monte-Carlo seeds per controller and scenario, >= 1.
        seed: Entropy of every draw (noise, payloads, disturbances).
        t_final: Horizon [s], a multiple of ``dt``.
        dt: Control period [s].
        offset: The move of the reference on every joint [rad].
        initial_offset: ``q0 = q_d(0) + initial_offset`` [rad].
        saturate: Clip torques to the URDF effort limits (and report
            ``saturation_fraction``).
        gains: Gains by controller name, replacing that controller's
            defaults key by key; the defaults are each class's
            ``default_gains_for`` at the reference's start.
        robot_options: Keyword arguments of ``load_robot``.
        executor: As in :func:`~finite_time_ctrl.study.run_study`; the
            default runs in this process.
        progress: A progress bar over the members on stderr: ``None``
            on a terminal only, True always, False (the default) never.
        max_members: Most members (scenarios x controllers x seeds),
            checked before anything is built; default
            :data:`~finite_time_ctrl.study.study.MAX_MEMBERS`.

    Returns:
        A pandas DataFrame, one row per scenario, controller, seed and
        joint: ``scenario``, ``controller``, ``seed``, ``joint``,
        ``success``, ``status``, ``message``, the metrics of
        :data:`~finite_time_ctrl.study.METRICS`, ``saturation_fraction``
        (with ``saturate``) and the scenarios' factor columns (NaN where
        a scenario does not set that factor).

    Raises:
        SettingError: If a controller or scenario name is unknown (naming
            it and listing the known ones), a scenario or gain is invalid,
            or a number is out of range.
        RobotNotFoundError: If the robot does not resolve.
    """
    import pandas as pd

    from ..loading import load_robot

    # Counted before the robot is loaded: the names against the built-in
    # scenarios (sized for the robot below).
    chosen = _scenarios(scenarios, SCENARIOS)
    _check_size(
        len(chosen), len(_controller_names(controllers)), seeds, max_members
    )
    if not isinstance(robot, Robot):
        robot = load_robot(robot, **(robot_options or {}))
    chosen = _scenarios(scenarios, scenarios_for(robot))
    table_gains = comparison_gains(robot, controllers, gains)
    studies = [
        _study(
            s,
            robot,
            table_gains,
            seeds,
            seed,
            t_final,
            dt,
            offset,
            initial_offset,
            saturate,
        )
        for s in chosen
    ]
    total = sum(len(s.members()) for s in studies)
    runner, owned = resolve(executor)
    bar = _Bar(total, progress)
    tables = []
    try:
        for scenario, study in zip(chosen, studies):
            table = run_study(study, runner, progress=bar.callback())
            table.insert(0, "scenario", scenario.name)
            tables.append(table.drop(columns=["member", "point"]))
    finally:
        bar.close()
        if owned:
            runner.close()
    table = pd.concat(tables, ignore_index=True)
    first = [*KEYS, "success", "status", "message", *METRICS]
    if saturate:
        first.append("saturation_fraction")
    rest = [c for c in table.columns if c not in first]
    return table[first + rest]


def _check_size(scenarios: int, controllers: int, seeds, max_members):
    """Refuse a comparison of more members than ``max_members``."""
    from ..study.study import MAX_MEMBERS

    limit = MAX_MEMBERS if max_members is None else max_members
    if isinstance(seeds, bool) or not isinstance(seeds, numbers.Integral):
        return  # the study says what is wrong with it
    total = scenarios * controllers * seeds
    if total > limit:
        raise SettingError(
            f"{scenarios} scenarios x {controllers} controllers x {seeds} "
            f"seeds are {total:.4g} members, more than max_members={limit}; "
            "use fewer seeds (ftc compare --seeds) or pass a larger "
            "max_members to compare()"
        )


def _controller_names(controllers) -> list:
    known = registry.of("law").classes()
    if controllers is None:
        # Rows of joint errors: the laws that track the joint reference.
        return [
            n
            for n, cls in known.items()
            if getattr(cls, "tracks", "joints") == "joints"
        ]
    if isinstance(controllers, str):
        controllers = [controllers]
    names = list(controllers)
    if not names:
        raise SettingError("controllers is empty; give None for all of them")
    for name in names:
        if name not in known:
            raise SettingError(
                f"no controller is named {name!r}; the known ones are "
                f"{', '.join(known)}"
            )
        if getattr(known[name], "tracks", "joints") != "joints":
            raise SettingError(
                f"{name!r} tracks a frame's pose, not the joint reference a "
                f"comparison's rows measure; track it with ftc track "
                f"--controller {name} --frame NAME"
            )
    if len(set(names)) != len(names):
        raise SettingError(f"a controller is named twice in {names}")
    return names


def _scenarios(scenarios, sized) -> list:
    """The scenarios asked for; built-in names give ``sized``'s."""
    if scenarios is None:
        return list(sized.values())
    if isinstance(scenarios, (str, Scenario)):
        scenarios = [scenarios]
    out = []
    for s in scenarios:
        if isinstance(s, Scenario):
            out.append(s)
        elif isinstance(s, str) and s in sized:
            out.append(sized[s])
        else:
            raise SettingError(
                f"no scenario is named {s!r}; the built-in ones are "
                f"{', '.join(SCENARIOS)} (define others in a TOML file, "
                f"docs/compare.md)"
            )
    if not out:
        raise SettingError("scenarios is empty; give None for all of them")
    seen = [s.name for s in out]
    twice = sorted({n for n in seen if seen.count(n) > 1})
    if twice:
        raise SettingError(f"scenarios named twice: {twice}")
    return out


def comparison_gains(robot, controllers=None, gains=None) -> dict:
    """Return the gains :func:`compare` gives each controller.

    Args:
        robot: The Robot.
        controllers: As in :func:`compare`.
        gains: As in :func:`compare`.

    Returns:
        Gains by controller CLI name, as plain data (lists, floats).

    Raises:
        SettingError: If a controller is unknown, or gains are given for
            one not compared.
        GainError: If a gain is invalid.
    """
    names = _controller_names(controllers)
    overrides = gains or {}
    unknown = sorted(set(overrides) - set(names))
    if unknown:
        raise SettingError(
            f"gains are given for {unknown}, which are not compared "
            f"(controllers: {names})"
        )
    mid = 0.5 * (robot.lower_position_limit + robot.upper_position_limit)
    if not np.all(np.isfinite(mid)):
        mid = robot.neutral()
    out = {}
    for name in names:
        cls = registry.of("law").get(name)
        gains = {
            **cls.default_gains_for(robot, mid),
            **overrides.get(name, {}),
        }
        out[name] = {k: _plain(v) for k, v in gains.items()}
        try:
            cls(robot, **out[name])
        except TypeError as err:
            raise SettingError(f"the gains of {name!r}: {err}") from None
    return out


def _study(
    scenario,
    robot,
    gains,
    seeds,
    seed,
    t_final,
    dt,
    offset,
    initial_offset,
    saturate,
) -> Study:
    for key, value in (("offset", offset), ("initial_offset", initial_offset)):
        if not (
            isinstance(value, numbers.Real)
            and not isinstance(value, bool)
            and np.isfinite(value)
        ):
            raise SettingError(
                f"{key} must be a finite number [rad]; got {value!r}"
            )
    try:
        study = Study(
            robot=robot,
            controllers=gains,
            factors=scenario.study_factors(),
            conditions=scenario.study_conditions(),
            trajectory={
                "kind": "quintic",
                "offset": float(offset),
                "duration": 0.5 * t_final,
            },
            t_final=t_final,
            dt=dt,
            seeds=seeds,
            seed=seed,
            initial_offset=float(initial_offset),
            saturate=bool(saturate),
            payload_frame=scenario.payload_frame,
            stages=scenario.stages,
            name=f"compare-{scenario.name}",
        )
    except SettingError as err:
        raise SettingError(f"scenario {scenario.name!r}: {err}") from None
    if scenario.disturbance is not None:
        _check_disturbance(scenario, robot, gains, study.dt)
    return study


def _check_disturbance(scenario, robot, gains, dt):
    """Build the scenario's disturbance once: a bad setting fails here."""
    from ..disturbances import TorqueDisturbance

    settings = dict(scenario.disturbance)
    kind, amplitude = settings.pop("kind"), settings.pop("amplitude")
    try:
        TorqueDisturbance(robot, kind, amplitude, **settings).check_period(dt)
    except SettingError as err:
        raise SettingError(f"scenario {scenario.name!r}: {err}") from None


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


class _Bar:
    """One progress bar over the members of every scenario's study."""

    def __init__(self, total, show):
        from ..progress import progress_bar

        self.bar = progress_bar(
            total, desc="ftc compare", unit="member", show=show
        )

    def callback(self):
        last = [0]

        def advance(done, total):
            self.bar.update(done - last[0])
            last[0] = done

        return advance

    def close(self):
        self.bar.close()
