"""``ftc track``: one controller tracking a trajectory on any robot."""

from __future__ import annotations

import json
import math
from pathlib import Path

from ._cartesian import (
    add_cartesian_options,
    cartesian_outputs,
    cartesian_reference,
)
from ._controller_options import (
    add_controller_options,
    add_stage_options,
    build_controller,
    build_stages,
    registry_help,
)
from ._options import (
    add_figure_options,
    add_tracking_options,
    port_number,
    positive_int,
)
from ._reference import (
    add_reference_options,
    center_and_span,
    numbers,
    reference,
)
from ._robot_options import add_robot_options, load_cli_robot

_HELP_TAIL = """\
A gain is a number (all joints) or a comma list of nv numbers: --gain
Kp=80 --gain Kd=30,20. A gains file is TOML or JSON, e.g. {"Kp": [80, 80,
40], "Kd": 30, "a1": 0.6}. A stage is NAME[:key=value...]; laws and stages
of other packages (entry points, docs/controllers.md) are listed too.
The reference q_d(t) is an offset about the centre configuration (the
middle of each limited joint's range, neutral for the others, unless
--center is given), with amplitudes capped at 0.4 of each range; the
robot starts at q_d(0) moved by --initial-offset on every joint (capped
at 0.25 of the range). Continuous joints: see docs/robots.md.
"""


def add_parser(sub) -> None:
    """Register ``ftc track``."""
    import argparse

    from .. import registry

    p = sub.add_parser(
        "track",
        help="track a trajectory on any robot with one controller",
        description=(
            "Simulate a sampled-data tracking loop on a robot given by "
            "name (ftc robots) or URDF path; write metrics.json (same "
            "per-joint layout as ftc paper), errors.png, torques.png and "
            "rollout.npz to --out."
        ),
        epilog=registry_help() + "\n" + _HELP_TAIL,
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
    add_controller_options(p)
    add_stage_options(p)
    add_reference_options(p)
    add_cartesian_options(p)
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
        default="pinocchio",
        metavar="NAME",
        help="simulator: pinocchio (RK4, the default), mujoco (MuJoCo's "
        "default integrator on the same model; pip install "
        '"finite_time_ctrl[mujoco]"; --substeps: mj_step calls per period)'
        f", or a plant of another package "
        f"({', '.join(registry.of('plant').available())})",
    )
    p.add_argument(
        "--dynamics",
        choices=("generic", "codegen"),
        default="generic",
        help="generic: Pinocchio's algorithms (default); codegen: the "
        "robot's dynamics compiled for its model, on the engine (built "
        "and cached on first use; generic, said in one line, where they "
        "cannot be had)",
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
        type=port_number,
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
    print(_what_ran(rollout))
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
    from ..exceptions import CompiledDynamicsWarning, LimitWarning
    from ..metrics_document import metrics_document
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
            else numbers(args.armature, "--armature")
        ),
    )
    center, span = center_and_span(robot)
    trajectory, target = cartesian_reference(args, robot, center)
    if trajectory is None:
        trajectory = reference(args, robot, center, span)
    q_ref0 = trajectory(trajectory.t_start).q
    controller = _sampled_damping(
        args, robot, build_controller(args, robot, q_ref0)
    )
    stages = build_stages(args, robot)
    offset = np.minimum(args.initial_offset, 0.25 * span)
    q0 = robot.integrate(q_ref0, offset)
    plant = _plant(args, robot)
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
        # --dynamics codegen that cannot be had: one line, generic runs.
        warnings.simplefilter("always", CompiledDynamicsWarning)
        rollout = simulate(
            plant,
            controller,
            trajectory,
            q0,
            t_final=args.t_final,
            dt=args.dt,
            sensor=stages["sensor"] or None,
            estimator=stages["estimator"],
            actuator=stages["actuator"] or None,
            disturbance=stages["disturbance"] or None,
            throw=False,
            saturate=args.saturate,
            check_limits=(
                None if args.check_limits == "off" else args.check_limits
            ),
            record_every=args.record_every,
            dynamics=args.dynamics,
        )
    for w in caught:
        print(f"ftc track: warning: {w.message}", file=sys.stderr)
    name = controller.label
    report = metrics_document({name: rollout}, {name: controller})
    report["robot"] = {"name": robot.name, "nq": robot.nq, "nv": robot.nv}
    if target is not None:
        cartesian_outputs(out, args, robot, rollout, target, report)
    out.write_text("metrics.json", json.dumps(report, indent=2))
    rollout.save(out.path("rollout.npz"))
    out.add("rollout.npz")
    if not args.no_figures:
        from ..tracking_figures import tracking_figures
        from ..units import joint_units

        for p in tracking_figures(
            rollout,
            out.staging,
            fmt=args.format,
            dpi=args.dpi,
            units=joint_units(robot),
            label=name,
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

    wrappable = (
        type(controller).batch_torques
        is InverseDynamicsController.batch_torques
    )
    if args.sampled_damping == "on" and not wrappable:
        raise SettingError(
            f"--sampled-damping on needs a computed-torque law (fidc, idc, "
            f"ctsm); {args.controller} computes its own torque: use "
            f"--sampled-damping off"
        )
    on = args.sampled_damping == "on" or (
        args.sampled_damping == "auto" and wrappable and robot.has_dissipation
    )
    return Compensation(controller) if on else controller


def _plant(args, robot):
    """Return the plant ``--plant`` names, with ``--substeps``.

    Raises:
        SettingError: If no plant has that name.
        PluginError: If a plant plugin failed to load.
    """
    from .. import registry
    from ..plants import MuJoCoPlant, PinocchioPlant

    cls = registry.of("plant").get(args.plant)
    if cls is PinocchioPlant:
        return PinocchioPlant(
            robot, substeps=args.substeps, dissipation=args.dissipation
        )
    if cls is MuJoCoPlant:
        return MuJoCoPlant(
            robot, substeps=args.substeps or 1, integrator="euler"
        )
    if args.substeps is None:
        return cls(robot)
    return cls(robot, substeps=args.substeps)


def _what_ran(rollout) -> str:
    """Say which engine ran the loop, with what, and why NumPy if so."""
    s = rollout.settings
    stages = [
        f"{kind} {s['pipeline'][kind]['class'].rsplit('.', 1)[-1]}"
        for kind in ("sensor", "estimator", "actuator")
        if s["pipeline"][kind] is not None
        and not s["pipeline"][kind]["class"].endswith(
            ("ExactSensor", "IdentityEstimator")
        )
    ]
    law = s["pipeline"]["law"]["class"].rsplit(".", 1)[-1]
    plant = s["plant"]["class"].rsplit(".", 1)[-1]
    where = (
        "the compiled engine"
        if s["engine"] == "cpp"
        else f"NumPy ({s['engine_reason']})"
    )
    parts = ", ".join([f"law {law}", *stages, f"plant {plant}"])
    return f"ran {parts} on {where}"


def _check_numbers(args) -> None:
    """Refuse non-finite or out-of-range numeric options, naming them.

    Raises:
        SettingError: The option, the range and the value.
    """
    from .._checks import period_count
    from ..exceptions import SettingError
    from ..validation import MAX_DAMPING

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
            (
                "--friction",
                args.friction,
                f"in [0, {MAX_DAMPING:g}] [N m s/rad]",
                lambda x: 0 <= x <= MAX_DAMPING,
            )
        )
    checks.append(("--ik-dt", args.ik_dt, "> 0 [s]", lambda x: x > 0))
    for option, value, want, ok in checks:
        if not math.isfinite(value) or (ok is not None and not ok(value)):
            raise SettingError(
                f"{option} must be a finite number {want}; got {value!r}"
            )
    period_count(args.t_final, args.dt, ("--t-final", "--dt"))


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


def _substeps(text: str) -> int:
    return positive_int(text, " (omit it for automatic substeps)")
