"""``ftc design``: FIDC gains for a settling time (and an effort budget)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ..progress import progress_bar
from . import _design_output_feedback
from ._options import add_tracking_options, finite_float, positive_float
from ._robot_options import add_robot_options, load_cli_robot

_EPILOG = """\
The reference and the initial state are ftc track's defaults (a sinusoid
about the centre configuration, --amplitude, --frequency, the robot at
rest, --initial-offset from q_d(0)), so that

  ftc track ROBOT --gains OUT/gains.json

runs the rollout the design was verified on (with the same --lock: the
command is printed at the end). A gripper's joints (their names say
finger or gripper) are locked unless --with-gripper: a finger is no arm
joint. Settling is to --tol (rad, or m on prismatic joints) under
the exact-model error dynamics, Eq. (9). The sampled loop shifts it by
O(dt) ("T sim"); the verification runs dt and dt/2 and extrapolates to
dt -> 0 ("T dt->0"), which must meet T* within two periods, and reports
the floor the hold leaves (docs/design.md).

With --controller ofidc the design is output-feedback FIDC's for the
stated sensors (--noise, --counts) and uncertainty (--mass-uncertainty,
--payload): the law's gains for --settle, the observer's bandwidth that
keeps it faster than the law on the heavier plant, its scale from the
noise; verified under those sensors on the nominal and the heavier
robot (docs/real_sensors.md). Track it with
ftc track ROBOT --controller ofidc --gains OUT/gains.json.
"""


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 < value <= 1.0:
        raise argparse.ArgumentTypeError(
            f"must be a fraction of the effort limits in (0, 1]; got {text!r}"
        )
    return value


def add_parser(sub) -> None:
    """Register ``ftc design``."""
    p = sub.add_parser(
        "design",
        help="FIDC gains for a settling time and an effort budget; "
        "output-feedback FIDC's for the sensors",
        description=(
            "Design per-joint FIDC gains that settle every joint by "
            "--settle seconds (Eq. (9) and the homogeneity's gain "
            "scaling), optionally check them against a fraction of the "
            "effort limits, verify both by simulation, and write "
            "gains.json (read by ftc track --gains) and design.json."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("robot", help="robot name or URDF path")
    p.add_argument(
        "--controller",
        choices=("fidc", "ofidc"),
        default="fidc",
        help="the law to design: fidc (default) or ofidc, output-feedback "
        "FIDC from encoder positions",
    )
    p.add_argument(
        "--settle",
        type=positive_float,
        required=True,
        help="settling time T* of every joint [s]",
    )
    p.add_argument(
        "--effort-budget",
        type=_fraction,
        default=None,
        metavar="FRACTION",
        help="keep every joint's peak |tau| within this fraction of its "
        "URDF effort limit; also report the fastest uniform speed-up that "
        "does",
    )
    p.add_argument(
        "--effort-limits",
        default=None,
        metavar="X[,X...]",
        help="effort limits per joint for --effort-budget [N m, or N on "
        "prismatic joints] (default: "
        "the URDF's)",
    )
    p.add_argument(
        "--tol",
        type=positive_float,
        default=1e-3,
        help="position tolerance settled to [rad] (default 1e-3)",
    )
    p.add_argument(
        "--a1",
        type=finite_float,
        default=0.5,
        help="position exponent of Eq. (7), in (0, 1) (default 0.5)",
    )
    p.add_argument(
        "--damping",
        type=positive_float,
        default=None,
        help="shape kd / kp^((2 - a2)/2) (default 1.84, the paper's link 1)",
    )
    p.add_argument(
        "--dt",
        type=positive_float,
        default=1e-3,
        help="control period of the verification [s] (default 1e-3)",
    )
    p.add_argument(
        "--t-final",
        type=positive_float,
        default=None,
        help="verification duration [s] (default 2 T* + 1)",
    )
    p.add_argument(
        "--accuracy",
        type=positive_float,
        default=None,
        help="also report the largest dt whose predicted floor is below "
        "this [rad]",
    )
    _design_output_feedback.add_options(p)
    add_robot_options(p)
    add_tracking_options(p)
    p.add_argument(
        "--with-gripper",
        action="store_true",
        help="also design gains for the gripper's joints (locked otherwise)",
    )
    p.add_argument(
        "--quiet", action="store_true", help="no progress bar on stderr"
    )
    p.add_argument(
        "--out",
        type=str,
        default=Path("out/design"),
        help="output directory (default out/design)",
    )
    p.set_defaults(func=run)


def run(args) -> int:
    """Design, verify, print and write; 0 if the verification passed."""
    from ..outputs import OutputDir

    settings = {
        "robot": args.robot,
        "controller": args.controller,
        "settle": args.settle,
        "effort_budget": args.effort_budget,
        "tol": args.tol,
        "dt": args.dt,
    }
    # The output directory and its lock first: a path that cannot be
    # written must fail before the design is computed.
    with OutputDir(args.out, "ftc design", settings) as out:
        report = _design_into(out, args)
        out.commit(verified=report["verified"])
    print(f"wrote {', '.join(out.names)}, manifest.json to {args.out}")
    locks = "".join(f" --lock {j}" for j in args.lock)
    gains = Path(args.out) / "gains.json"
    law = " --controller ofidc" if args.controller == "ofidc" else ""
    print(
        f"track with them: ftc track {args.robot}{locks}{law} --gains {gains}"
    )
    return 0 if report["verified"] else 1


def _design_and_verify(args, robot, trajectory, q0, T_star, t_final, bar):
    """Design the gains, check the effort budget, verify at dt and dt/2.

    Returns:
        ``(design, effort or None, {dt: settling times})``.

    Raises:
        SettingError: If the budget cannot be met or a verification
            rollout fails.
    """
    import numpy as np

    from .. import design
    from ..exceptions import SettingError
    from ..metrics import settling_time
    from ..simulate import simulate
    from ._reference import numbers

    kw = {} if args.damping is None else {"damping": args.damping}
    bar.set_postfix_str("gains")
    d = design.fidc_gains_for(
        robot,
        trajectory,
        q0,
        settling_time=T_star,
        a1=args.a1,
        tol=args.tol,
        **kw,
    )
    bar.update(1)
    effort = None
    if args.effort_budget is not None:
        limits = None
        if args.effort_limits is not None:
            limits = np.broadcast_to(
                numbers(args.effort_limits, "--effort-limits", size=robot.nv),
                (robot.nv,),
            )
        bar.set_postfix_str("effort budget")
        effort = design.fastest_within_effort(
            robot,
            trajectory,
            q0,
            d,
            budget=args.effort_budget,
            t_final=t_final,
            dt=args.dt,
            limits=limits,
        )
        bar.update(1)
        if effort.speedup < 1.0:
            fastest = T_star / effort.speedup
            raise SettingError(
                f"--settle {T_star:g} needs more than --effort-budget "
                f"{args.effort_budget:g} of the effort limits: the fastest "
                f"design within it settles in {fastest:.4g} s (speed-up "
                f"{effort.speedup:.4g}); ask --settle {1.01 * fastest:.3g} "
                f"or a larger budget"
            )
    ctrl = d.controller(robot)
    sim_T = {}
    for dt in (args.dt, 0.5 * args.dt):
        bar.set_postfix_str(f"verify at dt={dt:g} s")
        ro = simulate(
            robot, ctrl, trajectory, q0, t_final=t_final, dt=dt, throw=False
        )
        bar.update(1)
        if not ro.success:
            raise SettingError(
                f"the verification rollout failed: {ro.message}; try a "
                f"smaller --dt or a longer --settle"
            )
        T = settling_time(ro, args.tol)
        sim_T[dt] = np.where(np.isnan(T), np.inf, T)
    return d, effort, sim_T


def _design_into(out, args) -> dict:
    """Design, verify and print; stage gains.json and design.json."""
    import numpy as np

    from .. import design
    from .._checks import MAX_PERIODS, period_count
    from ..exceptions import SettingError
    from ..simulate import simulate
    from ..units import gripper_joints, joint_units, per_unit
    from ._reference import center_and_span, reference

    if not math.isfinite(args.initial_offset):
        raise SettingError(
            f"--initial-offset must be a finite number [rad]; got "
            f"{args.initial_offset!r}"
        )
    robot = load_cli_robot("design", args, args.robot, locked_joints=args.lock)
    grippers = [] if args.with_gripper else gripper_joints(robot)
    if grippers:
        print(
            f"ftc design: locking the gripper's joints "
            f"{', '.join(grippers)} (a finger is no arm joint; "
            f"--with-gripper designs them too)",
            file=sys.stderr,
        )
        args.lock = [*args.lock, *grippers]
        robot = load_cli_robot(
            "design", args, args.robot, locked_joints=args.lock
        )
    units = joint_units(robot)
    center, span = center_and_span(robot)
    args.trajectory, args.center, args.file = "sinusoid", None, None
    trajectory = reference(args, robot, center, span)
    q_ref0 = trajectory(trajectory.t_start).q
    q0 = robot.integrate(q_ref0, np.minimum(args.initial_offset, 0.25 * span))
    T_star = args.settle
    t_final = 2.0 * T_star + 1.0 if args.t_final is None else args.t_final
    if args.t_final is not None:
        n = period_count(t_final, args.dt, ("--t-final", "--dt"))
    elif not t_final / args.dt <= MAX_PERIODS:
        raise SettingError(
            f"--settle {T_star:g} asks for a verification over 2 T* + 1 = "
            f"{t_final:g} s, more than 2**53 periods of --dt {args.dt:g} s "
            f"(the instants k * dt a double tells apart); shorten --settle "
            f"or give --t-final"
        )
    else:
        n = round(t_final / args.dt)
    t_final = n * args.dt
    if t_final <= T_star:
        raise SettingError(
            f"--t-final must exceed --settle to verify it; got t_final="
            f"{t_final!r} s, settle={T_star!r} s"
        )
    if args.controller == "ofidc":
        return _design_output_feedback.design_into(
            out, args, robot, trajectory, q0, t_final
        )
    bar = progress_bar(
        3 + (args.effort_budget is not None),
        desc="ftc design",
        unit="step",
        show=False if args.quiet else None,
    )
    try:
        d, effort, sim_T = _design_and_verify(
            args, robot, trajectory, q0, T_star, t_final, bar
        )
    finally:
        bar.close()  # also on an error: its thread stops printing
    ctrl = d.controller(robot)
    ro = simulate(robot, ctrl, trajectory, q0, t_final=t_final, dt=args.dt)
    # The hold shifts the sampled transient by O(dt); two periods remove
    # that term (Richardson), leaving the sample grid's quantization
    # (2 T(dt/2) - T(dt) is within +-dt of the grid-free value) and the
    # O(dt^2) remainder, which a last crossing of tol near the extremum
    # of an overshoot magnifies: checked to 2 dt.
    T_dt, T_half = sim_T[args.dt], sim_T[0.5 * args.dt]
    T_zero = 2.0 * T_half - T_dt
    settled = np.abs(T_zero - d.predicted) <= 2.0 * args.dt
    peak = np.abs(ro.tau).max(axis=0)
    predicted_peak = np.abs(
        design.predicted_torques(robot, trajectory, d, 1.0, ro.t)
    ).max(axis=0)
    floor = design.measured_floor(ro, 0.5 * (T_star + t_final))
    within = True if effort is None else bool(np.all(peak <= effort.limit))
    names = robot.velocity_names
    head = (
        f"{'joint':<24} {'units':<8} {'Kp':>10} {'Kd':>9} {'T pred':>7} "
        f"{'T sim':>7} {'T dt->0':>7} {'|tau| pred':>10} {'|tau| sim':>10} "
        f"{'floor':>9}"
    )
    lines = [head, "-" * len(head)]
    for j in range(robot.nv):
        u = units[j]
        lines.append(
            f"{names[j][:24]:<24} {u.position + ', ' + u.effort:<8} "
            f"{d.Kp[j]:>10.4g} {d.Kd[j]:>9.4g} "
            f"{d.predicted[j]:>7.4f} {T_dt[j]:>7.4f} {T_zero[j]:>7.4f} "
            f"{predicted_peak[j]:>10.4g} {peak[j]:>10.4g} {floor[j]:>9.2e}"
        )
    print("\n".join(lines))
    print(
        f"a1={d.a1:g}, a2={d.a2:.6g}; settling to "
        f"{per_unit(args.tol, units)}; verified over {t_final:g} s at "
        f"dt={args.dt:g} s"
    )
    report = {
        "robot": robot.name,
        "locked_joints": list(args.lock),
        "joint_names": list(names),
        "units": [{"error": u.position, "effort": u.effort} for u in units],
        "settle": T_star,
        "tol": args.tol,
        "dt": args.dt,
        "t_final": t_final,
        "gains": d.gains,
        "predicted_settling_time": d.predicted.tolist(),
        "simulated_settling_time": [
            None if math.isinf(x) else float(x) for x in T_dt
        ],
        "simulated_settling_time_half_dt": [
            None if math.isinf(x) else float(x) for x in T_half
        ],
        "predicted_peak_abs_tau": predicted_peak.tolist(),
        "simulated_peak_abs_tau": peak.tolist(),
        "floor": floor.tolist(),
        "floor_exponent": design.floor_exponent(d.a1),
        "verified": bool(np.all(settled) and within),
    }
    if effort is not None:
        print(
            f"effort budget {args.effort_budget:g}: peak |tau| within "
            f"{np.round(effort.limit, 3).tolist()} "
            f"({per_unit(1, units, 'effort')[2:]}): "
            f"{'yes' if within else 'NO'}; the fastest uniform speed-up "
            f"within it is c={effort.speedup:.4g} (settling "
            f"{T_star / effort.speedup:.4g} s)"
        )
        report["effort"] = {
            "budget": args.effort_budget,
            "limit": effort.limit.tolist(),
            "fastest_speedup": effort.speedup,
            "bracket": list(effort.bracket),
            "fastest_simulated_peak_abs_tau": effort.simulated_peak.tolist(),
            "fastest_predicted_peak_abs_tau": effort.predicted_peak.tolist(),
        }
    if args.accuracy is not None:
        dt_max = design.largest_period(floor, args.dt, args.accuracy, d.a1)
        print(
            f"floor ~ dt^{design.floor_exponent(d.a1):g}: the largest dt "
            f"for |e| <= {per_unit(args.accuracy, units)} is {dt_max:.3g} s"
        )
        report["accuracy"] = {"target": args.accuracy, "largest_dt": dt_max}
    out.write_text("gains.json", json.dumps(d.gains, indent=2) + "\n")
    out.write_text("design.json", json.dumps(report, indent=2) + "\n")
    if not np.all(settled):
        late = [names[j] for j in np.flatnonzero(~settled)]
        print(
            f"NOT verified: {', '.join(late)}: the sampled settling time "
            f"extrapolated to dt -> 0 misses T* by more than 2 dt"
        )
    return report
