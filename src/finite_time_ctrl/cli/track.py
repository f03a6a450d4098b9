"""``ftc track``: one controller tracking a trajectory on any robot."""

from __future__ import annotations

import json
import math
from pathlib import Path

from ._options import (
    add_figure_options,
    add_tracking_options,
    positive_int,
)
from ._robot_options import add_robot_options, load_cli_robot
from .view import _port

TRAJECTORIES = ("sinusoid", "quintic", "spline", "file")

_HELP_TAIL = """\
A gain is a number (all joints) or a comma list of nv numbers. A gains
file is TOML or JSON, e.g. {"Kp": [80, 80, 40], "Kd": 30, "a1": 0.6}.
The reference q_d(t) is an offset about the centre configuration (the
middle of each limited joint's range, neutral for the others, unless
--center is given), with amplitudes capped at 0.4 of each range; the
robot starts at q_d(0) moved by --initial-offset on every joint (capped
at 0.25 of the range). Continuous joints: see docs/robots.md.
"""


def _gain_options(controllers) -> list[str]:
    """Return every gain name of the registered controllers, sorted."""
    names = set()
    for cls in controllers.values():
        names.update(cls.gain_names)
    return sorted(names, key=str.lower)


def _help(controllers) -> str:
    lines = [
        "default gains (per joint, overridable by --gains FILE, then "
        "by options):"
    ]
    for name, cls in controllers.items():
        lines.append(f"  {name:<5} {cls.gain_help}")
    return "\n".join(lines) + "\n" + _HELP_TAIL


def add_parser(sub) -> None:
    """Register ``ftc track``."""
    import argparse

    from ..controllers import registered

    controllers = registered()

    p = sub.add_parser(
        "track",
        help="track a trajectory on any robot with one controller",
        description=(
            "Simulate a sampled-data tracking loop on a robot given by "
            "name (ftc robots) or URDF path; write metrics.json (same "
            "per-joint layout as ftc paper), errors.png, torques.png and "
            "rollout.npz to --out."
        ),
        epilog=_help(controllers),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("robot", help="robot name or URDF path")
    add_robot_options(p)
    add_tracking_options(p)
    p.add_argument(
        "--friction",
        type=float,
        default=None,
        help="viscous friction added on every joint [N m s/rad]",
    )
    p.add_argument(
        "--armature",
        default=None,
        metavar="X[,X...]",
        help="rotor inertia per joint (or one for all) added to M(q) [kg m^2]",
    )
    p.add_argument("--controller", choices=list(controllers), default="fidc")
    p.add_argument(
        "--gains", type=Path, default=None, help="TOML or JSON file of gains"
    )
    for name in _gain_options(controllers):
        p.add_argument(
            f"--{name.lower()}",
            dest=f"gain_{name}",
            default=None,
            metavar="X[,X...]",
            help=f"gain {name}",
        )
    p.add_argument("--trajectory", choices=TRAJECTORIES, default="sinusoid")
    p.add_argument(
        "--offset",
        default="0.5",
        help="quintic displacement per joint [rad] (default 0.5)",
    )
    p.add_argument(
        "--duration",
        type=float,
        default=None,
        help="quintic duration [s] (default: t-final / 2)",
    )
    p.add_argument(
        "--file",
        type=Path,
        default=None,
        help="CSV/.npz of (t, q): samples for --trajectory file, "
        "waypoints for --trajectory spline",
    )
    p.add_argument(
        "--center",
        default=None,
        help="centre configuration, nq comma-separated values",
    )
    p.add_argument(
        "--t-final", type=float, default=2.0, help="duration [s] (default 2)"
    )
    p.add_argument(
        "--dt",
        type=float,
        default=1e-3,
        help="control period [s] (default 1e-3)",
    )
    p.add_argument(
        "--substeps",
        type=_substeps,
        default=None,
        help="RK4 steps per period, an integer >= 1 (default: steps of at "
        "most 1 ms where the plant steps exponentially; otherwise enough "
        "for its damping and friction to be integrated stably)",
    )
    p.add_argument(
        "--dissipation",
        choices=("auto", "implicit", "explicit"),
        default="auto",
        help="how the Pinocchio plant integrates damping and friction: "
        "exponential RK4, exact in their linear part (implicit), plain RK4 "
        "with substeps for stability (explicit), or exponential only where "
        "h * rate > 0.25 (auto, the default)",
    )
    p.add_argument(
        "--sampled-damping",
        choices=("auto", "on", "off"),
        default="auto",
        help="compensate damping and friction for the held torque "
        "(SampledDampingCompensation); auto: on for a computed-torque "
        "law (fidc, idc, ctsm) on a robot with damping or friction",
    )
    p.add_argument(
        "--plant",
        choices=("pinocchio", "mujoco"),
        default="pinocchio",
        help="simulator: Pinocchio's RK4 (default) or MuJoCo's default "
        "integrator on the same URDF (pip install "
        '"finite_time_ctrl[mujoco]"; --substeps: mj_step calls per period)',
    )
    p.add_argument(
        "--saturate",
        action="store_true",
        help="clip torques to the URDF effort limits",
    )
    p.add_argument(
        "--check-limits",
        choices=("off", "warn", "error"),
        default="warn",
        help="check the reference against position and velocity "
        "limits (default warn)",
    )
    p.add_argument("--no-figures", action="store_true")
    add_figure_options(p, dpi=100.0)
    p.add_argument(
        "--html",
        type=Path,
        metavar="FILE",
        help="also write a self-contained HTML replay (opens from disk)",
    )
    p.add_argument(
        "--meshcat",
        action="store_true",
        help="after the rollout, replay it live on 127.0.0.1 until Ctrl-C",
    )
    p.add_argument(
        "--port",
        type=_port,
        default=7000,
        help="first port tried by --meshcat (default 7000; the next free "
        "one is used if it is taken; 0: any free port)",
    )
    p.add_argument(
        "--record-every",
        type=positive_int,
        default=1,
        metavar="K",
        help="keep every K-th sample (and the last) in rollout.npz and the "
        "metrics: a long rollout in less memory (default 1: every period)",
    )
    p.add_argument(
        "--out",
        type=str,
        default=Path("out/track"),
        help="output directory (default out/track)",
    )
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the rollout and write its outputs."""
    import numpy as np

    from ..outputs import OutputDir

    _check_numbers(args)
    # The output directory and its lock first: a path that cannot be
    # written, or a run already writing there, must fail before the
    # rollout is computed, not after.
    with OutputDir(args.out, "ftc track", _manifest_settings(args)) as out:
        robot, name, rollout = _rollout_into(out, args)
        # A diverged rollout is published too, as the record of the
        # failure; metrics.json and the manifest say it failed.
        out.commit(success=rollout.success)
    final = np.abs(rollout.e[-1]).max() if len(rollout) else float("nan")
    print(
        f"{robot.name}: {name} over {rollout.t[-1]:.3g} s, dt={args.dt:g} s: "
        f"{rollout.message}; final max |e| = {final:.3g}"
    )
    print(f"wrote {', '.join(out.names)}, manifest.json to {args.out}")
    if args.html or args.meshcat:
        _view(args, robot, {name: rollout})
    return 0 if rollout.success else 1


def _rollout_into(out, args):
    """Simulate and stage the outputs in ``out``; return what was run."""
    import sys
    import warnings

    import numpy as np

    from ..controllers import SampledDampingCompensation
    from ..exceptions import LimitWarning
    from ..plants import PinocchioPlant
    from ..report import metrics_document
    from ..simulate import simulate

    robot = load_cli_robot(
        "track",
        args,
        args.robot,
        locked_joints=args.lock,
        viscous_friction=args.friction,
        armature=(
            None
            if args.armature is None
            else _floats(args.armature, "--armature")
        ),
    )
    center, span = _center_and_span(robot)
    trajectory = _trajectory(args, robot, center, span)
    q_ref0 = trajectory(trajectory.t_start).q
    controller = _sampled_damping(
        args, robot, _controller(args, robot, q_ref0)
    )
    offset = np.minimum(args.initial_offset, 0.25 * span)
    q0 = robot.integrate(q_ref0, offset)
    if args.plant == "mujoco":
        from ..plants import MuJoCoPlant

        plant = MuJoCoPlant(
            robot, substeps=args.substeps or 1, integrator="euler"
        )
    else:
        plant = PinocchioPlant(
            robot, substeps=args.substeps, dissipation=args.dissipation
        )
    rate = robot.damping_rate(q0)
    compensated = isinstance(controller, SampledDampingCompensation)
    if rate * args.dt > 0.25 and not compensated:
        print(
            f"ftc track: warning: the URDF damping relaxes joint velocities "
            f"at {rate:.3g} 1/s, faster than the control period dt="
            f"{args.dt:g} s resolves (rate * dt = {rate * args.dt:.2g} > "
            f"0.25); a torque computed as if continuous cannot compensate "
            f"it and tracking degrades; try --sampled-damping on, or --dt "
            f"{0.25 / rate:.2g}",
            file=sys.stderr,
        )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", LimitWarning)
        rollout = simulate(
            plant,
            controller,
            trajectory,
            q0,
            t_final=args.t_final,
            dt=args.dt,
            throw=False,
            saturate=args.saturate,
            check_limits=(
                None if args.check_limits == "off" else args.check_limits
            ),
            record_every=args.record_every,
        )
    for w in caught:
        print(f"ftc track: warning: {w.message}", file=sys.stderr)
    name = controller.label
    report = metrics_document({name: rollout}, {name: controller})
    report["robot"] = {"name": robot.name, "nq": robot.nq, "nv": robot.nv}
    out.write_text("metrics.json", json.dumps(report, indent=2))
    rollout.save(out.path("rollout.npz"))
    out.add("rollout.npz")
    if not args.no_figures:
        from ..tracking_figures import tracking_figures

        for p in tracking_figures(
            rollout, out.staging, fmt=args.format, dpi=args.dpi
        ):
            out.add(p.name)
    return robot, name, rollout


def _sampled_damping(args, robot, controller):
    """Wrap the law in SampledDampingCompensation as --sampled-damping says.

    Raises:
        SettingError: If ``on`` is asked of a law it cannot wrap.
    """
    from ..controllers import InverseDynamicsController
    from ..controllers import SampledDampingCompensation as Compensation
    from ..exceptions import SettingError

    wrappable = type(controller).torques is InverseDynamicsController.torques
    if args.sampled_damping == "on" and not wrappable:
        raise SettingError(
            f"--sampled-damping on needs a computed-torque law (fidc, idc, "
            f"ctsm); {args.controller} computes its own torque: use "
            f"--sampled-damping off"
        )
    on = args.sampled_damping == "on" or (
        args.sampled_damping == "auto" and wrappable and robot.has_dissipation
    )
    return Compensation(controller, dt=args.dt) if on else controller


def _check_numbers(args) -> None:
    """Refuse non-finite or out-of-range numeric options, naming them.

    Raises:
        SettingError: The option, the range and the value.
    """
    from ..exceptions import SettingError

    checks = [
        ("--dt", args.dt, "> 0 [s]", lambda x: x > 0),
        ("--t-final", args.t_final, "> 0 [s]", lambda x: x > 0),
        ("--initial-offset", args.initial_offset, "[rad]", None),
    ]
    if args.duration is not None:
        checks.append(
            ("--duration", args.duration, "> 0 [s]", lambda x: x > 0)
        )
    if args.friction is not None:
        checks.append(
            ("--friction", args.friction, ">= 0 [N m s/rad]", lambda x: x >= 0)
        )
    for option, value, want, ok in checks:
        if not math.isfinite(value) or (ok is not None and not ok(value)):
            raise SettingError(
                f"{option} must be a finite number {want}; got {value!r}"
            )


def _manifest_settings(args) -> dict:
    """Return the command line's options, JSON-ready, for the manifest."""
    return {
        key: (str(value) if isinstance(value, Path) else value)
        for key, value in sorted(vars(args).items())
        if key != "func"
    }


def _view(args, robot, rollouts) -> None:
    """Write the HTML replay and/or serve the live one."""
    from ..viewer import export_html, serve

    if args.html:
        path = export_html(robot, rollouts, args.html)
        size = path.stat().st_size / 1e6
        print(f"wrote {path} ({size:.2f} MB): open it in a browser")
    if args.meshcat:
        serve(
            robot,
            rollouts,
            port=args.port,
            echo=lambda line: print(line, flush=True),
        )


def _center_and_span(robot):
    """Return the default centre (mid-range) and each velocity's range.

    Joints with finite position limits are centred in their range, the
    others at their neutral value; the span is the range width per velocity
    (inf without limits), used to keep default amplitudes inside it.
    """
    import numpy as np

    from ..limits import position_limited_joints

    center = robot.neutral()
    span = np.full(robot.nv, np.inf)
    model = robot.model
    for name, k, lo, hi in position_limited_joints(robot):
        center[k] = 0.5 * (lo + hi)
        span[model.joints[model.getJointId(name)].idx_v] = hi - lo
    return center, span


def _substeps(text: str) -> int:
    return positive_int(text, " (omit it for automatic substeps)")


def _floats(text, name, error=None, size=None):
    """Return a number or a list of numbers from ``"x"`` or ``"x,y,..."``.

    Raises:
        ``error`` (SettingError by default): If the text is not numbers.
        ShapeError: If ``size`` is given and a list has another length.
    """
    from ..exceptions import SettingError, ShapeError

    error = SettingError if error is None else error
    try:
        values = [float(x) for x in str(text).split(",") if x.strip()]
    except ValueError:
        raise error(
            f"{name} must be a number or a comma-separated list of numbers; "
            f"got {text!r}"
        ) from None
    if not values:
        raise error(f"{name} is empty")
    if not all(math.isfinite(x) for x in values):
        raise error(f"{name} must be finite; got {text!r}")
    if len(values) == 1:
        return values[0]
    if size is not None and len(values) != size:
        raise ShapeError(
            f"{name} has {len(values)} values but the robot has "
            f"{size} joints; give one value or {size}"
        )
    return values


def _trajectory(args, robot, default_center, span):
    import numpy as np

    from ..exceptions import ShapeError, TrajectoryError
    from ..trajectories import Quintic, SampledTrajectory, Sinusoid, Spline

    center = default_center
    if args.center is not None:
        center = np.atleast_1d(_floats(args.center, "--center", size=robot.nq))
        if center.shape != (robot.nq,):
            raise ShapeError(
                f"--center has {center.size} values but the robot has "
                f"nq={robot.nq}"
            )
    kind = args.trajectory
    if kind in ("file", "spline"):
        if args.file is None:
            raise TrajectoryError(f"--trajectory {kind} needs --file PATH")
        sampled = SampledTrajectory.from_file(robot, args.file)
        if kind == "file":
            return sampled
        return Spline(robot, sampled.times, sampled.sample(sampled.times).q)
    if kind == "quintic":
        duration = (
            args.t_final / 2.0 if args.duration is None else args.duration
        )
        offset = np.minimum(
            _floats(args.offset, "--offset", size=robot.nv), 0.4 * span
        )
        # Start below the centre so the motion stays inside the range.
        start = robot.integrate(center, -0.5 * offset)
        return Quintic(robot, start, offset=offset, duration=duration)
    amplitude = np.minimum(
        _floats(args.amplitude, "--amplitude", size=robot.nv), 0.4 * span
    )
    return Sinusoid(
        robot,
        amplitude,
        _floats(args.frequency, "--frequency", size=robot.nv),
        center=center,
    )


#: Largest gains file read [bytes]: a table of gains is a few hundred.
MAX_GAINS_BYTES = 1 << 20


def _read_gains(path: Path) -> dict:
    """Return the gains of a TOML or JSON file, each number(s) checked.

    Raises:
        FileNotFoundError: If there is no such file.
        GainError: If the file is too large, not UTF-8, not valid TOML or
            JSON (nesting too deep included), not a table, or a gain is not
            a finite number or a flat list of them.
    """
    from ..exceptions import GainError

    if not path.is_file():
        raise FileNotFoundError(f"gains file not found: {path}")
    size = path.stat().st_size
    if size > MAX_GAINS_BYTES:
        raise GainError(
            f"{path}: {size} bytes is not a gains file (at most "
            f"{MAX_GAINS_BYTES} bytes)"
        )
    kind = "TOML" if path.suffix.lower() == ".toml" else "JSON"
    try:
        text = path.read_bytes().decode("utf-8-sig")
        data = _toml().loads(text) if kind == "TOML" else json.loads(text)
    except (ValueError, RecursionError) as err:
        # UnicodeDecodeError, JSONDecodeError and TOMLDecodeError are
        # ValueErrors; a deeply nested document exhausts the recursion.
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


def _toml():
    try:
        import tomllib
    except ImportError:  # Python 3.10
        try:
            import tomli as tomllib
        except ImportError:
            raise ImportError(
                "reading a TOML gains file needs Python >= 3.11 or "
                "'pip install tomli'; or write the gains as JSON"
            ) from None
    return tomllib


def _controller(args, robot, q_start):
    """Build the chosen controller: defaults, then the file, then options."""
    from ..controllers import controller_class
    from ..exceptions import GainError

    cls = controller_class(args.controller)
    gains = cls.default_gains_for(robot, q_start)
    given = _read_gains(args.gains) if args.gains else {}
    for name in cls.gain_names:
        value = getattr(args, f"gain_{name}", None)
        if value is not None:
            given[name] = _floats(value, f"--{name.lower()}", GainError)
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
