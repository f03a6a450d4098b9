"""``ftc view``: watch saved rollouts live in a browser, or as an HTML page."""

from __future__ import annotations

import sys
from pathlib import Path

from ._options import port_number
from ._robot_options import (
    add_robot_options,
    package_dirs,
    printed_model_warnings,
)

#: Accepted ``--fps`` [frames/s] and ``--speed`` [simulated s per s]: the
#: number of frames drawn is the rollout's duration times fps / speed, so
#: both ends are bounded (``--fps 1e9`` or ``--speed 1e-9`` asked for
#: billions of frames and ended in MemoryError).
FPS_RANGE = (1.0, 240.0)
SPEED_RANGE = (0.01, 100.0)


def add_parser(sub) -> None:
    """Register ``ftc view``."""
    p = sub.add_parser(
        "view",
        help="replay saved rollouts (.npz) in a browser",
        description=(
            "Replay rollouts saved by `ftc paper` or Rollout.save: live, "
            "served on 127.0.0.1 until Ctrl-C, or written as a "
            "self-contained HTML page with --html. Several rollouts play "
            "side by side."
        ),
    )
    p.add_argument("rollouts", nargs="+", type=Path, metavar="ROLLOUT.npz")
    p.add_argument(
        "--html",
        type=Path,
        metavar="FILE",
        help="write a self-contained page to FILE instead of serving",
    )
    p.add_argument(
        "--robot",
        metavar="NAME_OR_URDF",
        help="the robot simulated (default: from the rollout's settings)",
    )
    p.add_argument(
        "--lock",
        action="append",
        default=None,
        metavar="JOINT",
        help="lock a joint at its neutral value (repeatable; default: the "
        "joints the rollout's robot had locked, as it records them)",
    )
    add_robot_options(p)
    p.add_argument(
        "--speed",
        type=lambda text: _in_range(text, SPEED_RANGE),
        default=1.0,
        help="simulation seconds per second, in [%g, %g] (default: 1)"
        % SPEED_RANGE,
    )
    p.add_argument(
        "--fps",
        type=lambda text: _in_range(text, FPS_RANGE),
        default=30.0,
        help="frames drawn per second, in [%g, %g] (default: 30)" % FPS_RANGE,
    )
    p.add_argument(
        "--port",
        type=port_number,
        default=7000,
        help="first port tried; the next free one is used if "
        "it is taken (default: 7000)",
    )
    p.add_argument(
        "--no-ghost",
        action="store_true",
        help="do not draw the translucent robot at q_d",
    )
    p.add_argument(
        "--no-traces",
        action="store_true",
        help="do not draw the end-effector paths",
    )
    p.add_argument(
        "--once",
        action="store_true",
        help="play once and exit instead of looping",
    )
    p.add_argument(
        "--no-wait",
        action="store_true",
        help="start playing without waiting for a browser",
    )
    p.set_defaults(func=run)


def _in_range(text: str, bounds) -> float:
    """Parse a number in the closed interval ``bounds`` (argparse reports)."""
    import argparse
    import math

    lo, hi = bounds
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (math.isfinite(value) and lo <= value <= hi):
        raise argparse.ArgumentTypeError(
            f"must be a number in [{lo:g}, {hi:g}]; got {text!r}"
        )
    return value


def run(args) -> int:
    """Serve or write the replay."""
    from ..rollout import Rollout
    from ..viewer import export_html, serve
    from ..viewer.robots import robot_for_rollout

    rollouts = {}
    for path in args.rollouts:
        try:
            rollouts[path.stem] = Rollout.load(path)
        except ValueError as err:  # not a rollout (.npz of something else)
            print(f"ftc view: error: {err}", file=sys.stderr)
            return 2
    first = next(iter(rollouts.values()))
    with printed_model_warnings("view"):
        robot = robot_for_rollout(
            first,
            args.robot,
            package_dirs=package_dirs(args),
            strict=not args.lenient,
            locked_joints=args.lock,
            actuation=args.actuation,
        )
    ghost = not args.no_ghost
    traces = not args.no_traces
    if args.html:
        out = export_html(
            robot,
            rollouts,
            args.html,
            fps=args.fps,
            speed=args.speed,
            ghost=ghost if args.no_ghost else "auto",
            traces=traces,
        )
        size = out.stat().st_size / 1e6
        print(f"wrote {out} ({size:.2f} MB): open it in a browser")
        return 0
    serve(
        robot,
        rollouts,
        port=args.port,
        speed=args.speed,
        fps=args.fps,
        ghost=ghost,
        traces=traces,
        once=args.once,
        wait=not args.no_wait,
        echo=lambda line: print(line, flush=True),
    )
    return 0
