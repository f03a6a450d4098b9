"""``ftc compare``: the controllers side by side under real conditions."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ._options import (
    add_figure_options,
    finite_float,
    positive_float,
    positive_int,
)
from ._robot_options import add_robot_options, load_cli_robot
from .study import EXIT_INCOMPLETE


def add_parser(sub) -> None:
    """Register ``ftc compare``."""
    p = sub.add_parser(
        "compare",
        help="run the controllers through scenarios of real conditions",
        description=(
            "Run every controller (or those of --controllers) through "
            "scenarios (model mismatch, friction, noise, quantization, "
            "delays, disturbances: the built-in ones, --scenarios, and "
            "those of --scenarios-file) over Monte-Carlo seeds; write "
            "DIR/table.csv and DIR/table.parquet (one row per scenario, "
            "controller, seed and joint), DIR/summary.csv, one figure per "
            "scenario and overview maps (see docs/compare.md)."
        ),
    )
    p.add_argument(
        "--robot",
        default="paper_2dof",
        help="robot name (ftc robots) or URDF path (default paper_2dof)",
    )
    p.add_argument(
        "--lock",
        action="append",
        default=[],
        metavar="JOINT",
        help="lock a joint at its neutral value (repeatable), e.g. "
        "panda_finger_joint1",
    )
    add_robot_options(p)
    p.add_argument(
        "--controllers",
        metavar="NAME,...",
        help="controllers to compare (default: all of ftc track's that track "
        "the joint reference)",
    )
    p.add_argument(
        "--scenarios",
        metavar="NAME,...",
        help="built-in scenarios to run (default: all of them, or none "
        "with --scenarios-file); --list-scenarios shows them",
    )
    p.add_argument(
        "--scenarios-file",
        type=Path,
        metavar="TOML",
        help="a TOML file of further scenarios (and gains)",
    )
    p.add_argument(
        "--list-scenarios",
        action="store_true",
        help="print the built-in scenarios and exit",
    )
    p.add_argument(
        "--seeds",
        type=positive_int,
        default=2,
        help="Monte-Carlo seeds per controller and scenario (default 2)",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        help="entropy of every draw (default 0): same seed, same table",
    )
    p.add_argument(
        "--t-final",
        type=positive_float,
        default=2.0,
        help="horizon [s] (default 2; the move takes the first half)",
    )
    p.add_argument(
        "--dt",
        type=positive_float,
        default=1e-3,
        help="control period [s] (default 1e-3)",
    )
    p.add_argument(
        "--offset",
        type=finite_float,
        default=0.3,
        help="the move on every joint [rad] (default 0.3)",
    )
    p.add_argument(
        "--initial-offset",
        type=finite_float,
        default=0.05,
        help="initial position error on every joint [rad] (default 0.05)",
    )
    p.add_argument(
        "--no-saturate",
        action="store_true",
        help="do not clip torques to the URDF effort limits",
    )
    p.add_argument(
        "--executor",
        choices=("processes", "in-process"),
        default="processes",
        help="local worker processes, one per core (default), or this process",
    )
    p.add_argument(
        "--workers",
        type=positive_int,
        help="local worker processes (default: the usable cores)",
    )
    p.add_argument(
        "--out",
        default="compare_out",
        help="output directory or fsspec URL such as s3://bucket/compare "
        "(default: compare_out/)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--no-figures", action="store_true", help="skip the figures"
    )
    add_figure_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the comparison and write its outputs."""
    from ..comparison import (
        compare,
        comparison_gains,
        read_scenarios,
        scenarios_for,
    )
    from ..comparison._outputs import MEMBER, stage_outputs
    from ..outputs import OutputDir
    from ..study.executors import from_options
    from ..units import joint_units

    if args.list_scenarios:
        _list_scenarios(args, scenarios_for)
        return 0
    scenarios, gains = [], {}
    if args.scenarios_file is not None:
        scenarios, gains = read_scenarios(args.scenarios_file)
    if args.scenarios is not None:
        named = _names(args.scenarios, "--scenarios")
        scenarios = [*named, *scenarios]
    elif args.scenarios_file is None:
        scenarios = None
    controllers = (
        None
        if args.controllers is None
        else _names(args.controllers, "--controllers")
    )
    settings = {
        "robot": args.robot,
        "locked_joints": args.lock,
        "controllers": controllers,
        "scenarios": args.scenarios,
        "scenarios_file": (
            None if args.scenarios_file is None else str(args.scenarios_file)
        ),
        "seeds": args.seeds,
        "seed": args.seed,
        "t_final": args.t_final,
        "dt": args.dt,
        "offset": args.offset,
        "initial_offset": args.initial_offset,
        "saturate": not args.no_saturate,
    }
    # The lock first: a busy or unwritable directory fails before the run.
    with OutputDir(args.out, "ftc compare", settings) as out:
        robot = load_cli_robot(
            "compare", args, args.robot, locked_joints=args.lock
        )
        gains = comparison_gains(robot, controllers, gains)
        out.settings["gains"] = gains
        executor = from_options(args.executor, args.workers)
        start = time.perf_counter()
        try:
            table = compare(
                robot,
                controllers,
                scenarios,
                seeds=args.seeds,
                seed=args.seed,
                t_final=args.t_final,
                dt=args.dt,
                offset=args.offset,
                initial_offset=args.initial_offset,
                saturate=not args.no_saturate,
                gains=gains,
                executor=executor,
                progress=not args.quiet and None,
            )
        finally:
            executor.close()
        seconds = time.perf_counter() - start
        # What each scenario was, for the record (names alone may change).
        sized = scenarios_for(robot)
        out.settings["scenario_definitions"] = [
            (sized[s] if isinstance(s, str) else s).describe()
            for s in (list(sized) if scenarios is None else scenarios)
        ]
        stage_outputs(
            table,
            out,
            figures=not args.no_figures,
            fmt=args.format,
            dpi=args.dpi,
            units=joint_units(robot),
        )
    members = table.drop_duplicates(MEMBER)
    not_run = members["status"].eq(-2)
    print(
        f"{robot.name}: {table['controller'].nunique()} controllers x "
        f"{table['scenario'].nunique()} scenarios x {args.seeds} seeds in "
        f"{seconds:.1f} s, {int((~members['success'] & ~not_run).sum())} "
        f"failed, {int(not_run.sum())} not run; table "
        f"{args.out}/table.csv (and .parquet)"
    )
    if not_run.any():
        reason = members.loc[not_run, "message"].iloc[0]
        print(
            f"ftc compare: {int(not_run.sum())} rollouts were not run "
            f"({reason}); the output is marked incomplete",
            file=sys.stderr,
        )
        return EXIT_INCOMPLETE
    return 0


def _names(text: str, option: str) -> list:
    """Split ``a,b,c``; refuse empty names."""
    from ..exceptions import SettingError

    names = [n.strip() for n in text.split(",")]
    if not all(names):
        raise SettingError(
            f"{option} is a comma-separated list of names; got {text!r}"
        )
    return names


def _list_scenarios(args, scenarios_for) -> None:
    """Print the built-in scenarios with the magnitudes for --robot."""
    from ..comparison.builtin import reference_scales, robot_scales

    robot = load_cli_robot(
        "compare", args, args.robot, locked_joints=args.lock
    )
    sized = scenarios_for(robot)
    inertia, mass = robot_scales(robot)
    paper_inertia, paper_mass = reference_scales()
    print(
        f"for {robot.name}: torques sized for its least inertial joint "
        f"(smallest M_jj {inertia:.3g} kg m^2 at neutral; the paper's "
        f"arm: {paper_inertia:.3g}), payloads for its mass ({mass:.3g} kg; "
        f"the paper's arm: {paper_mass:.3g})"
    )
    width = max(len(n) for n in sized)
    for name, s in sized.items():
        print(f"{name:<{width}}  {s.description}")
