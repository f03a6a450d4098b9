"""``ftc design --controller ofidc``: output-feedback FIDC for the sensors."""

from __future__ import annotations

import json
import math


def add_options(p) -> None:
    """Add the sensor and uncertainty options of the output-feedback design."""
    from ._options import finite_float

    g = p.add_argument_group(
        "output-feedback FIDC (--controller ofidc, docs/real_sensors.md)"
    )
    g.add_argument(
        "--noise",
        type=_non_negative,
        default=0.0,
        help="standard deviation of the position noise [rad] (default 0)",
    )
    g.add_argument(
        "--counts",
        type=_counts,
        default=None,
        help="encoder counts per revolution (default: not quantized)",
    )
    g.add_argument(
        "--mass-uncertainty",
        type=finite_float,
        default=0.2,
        help="how much heavier every link may be, a fraction (default 0.2)",
    )
    g.add_argument(
        "--payload",
        type=_non_negative,
        default=0.0,
        help="heaviest payload at the tip [kg] (default 0)",
    )
    g.add_argument(
        "--degree",
        type=finite_float,
        default=-0.1,
        help="the observer's homogeneity degree d in [-1/3, 0) "
        "(a1 = 1 + 2 d; default -0.1)",
    )


def design_into(out, args, robot, trajectory, q0, t_final) -> dict:
    """Design, verify under the stated sensors, print; stage the files.

    The verification runs the designed law at ``--dt`` on the nominal
    robot and on the robot with the stated uncertainty (heavier links and
    the payload at the tip), both with the stated encoders and noise
    (seed 0). It is verified if the nominal rollout settles to ``--tol``
    within the horizon (the noise's own level permitting: to
    ``max(tol, 4 sigma)``) and the uncertain one runs to the end; the
    uncertain one's settling is reported, not required (tracking a moving
    reference on a plant the model does not know leaves a lag).
    """
    import numpy as np

    from .. import design
    from ..metrics import settling_time
    from ..mismatch import perturbed
    from ..sensors import Encoders
    from ..simulate import simulate
    from ..tip_frame import tip_frame

    d = design.output_feedback_gains_for(
        robot,
        trajectory,
        q0,
        settling_time=args.settle,
        noise=args.noise,
        counts=args.counts,
        mass_uncertainty=args.mass_uncertainty,
        payload=args.payload,
        degree=args.degree,
        tol=args.tol,
    )
    law = d.controller(robot)
    sensor = Encoders(robot, args.counts, noise=args.noise, seed=0)
    heavy = perturbed(
        robot,
        mass_scale=1.0 + args.mass_uncertainty,
        payload=(args.payload, tip_frame(robot)) if args.payload else None,
    )
    tol = max(args.tol, 4.0 * d.sigma)
    simulated = {}
    ran = True
    for name, plant in (("nominal", robot), ("uncertain", heavy)):
        ro = simulate(
            plant,
            law,
            trajectory,
            q0,
            t_final=t_final,
            dt=args.dt,
            sensor=sensor,
            throw=False,
        )
        ran = ran and ro.success
        times = (
            [math.inf] * robot.nv
            if not ro.success
            else np.where(np.isnan(T := settling_time(ro, tol)), math.inf, T)
        )
        simulated[name] = np.array(times)
    spread = design.noise_spread(d.omega, d.sigma, args.dt)
    names = robot.velocity_names
    head = (
        f"{'joint':<24} {'Kp':>8} {'Kd':>7} {'omega':>7} {'beta':>6} "
        f"{'T pred':>7} {'T nom':>7} {'T unc':>7} {'sd v_hat':>9}"
    )
    lines = [head, "-" * len(head)]
    for j in range(robot.nv):
        lines.append(
            f"{names[j][:24]:<24} {d.law.Kp[j]:>8.4g} {d.law.Kd[j]:>7.4g} "
            f"{d.omega[j]:>7.4g} {d.inertia_ratio[j]:>6.3f} "
            f"{d.law.predicted[j]:>7.4f} {simulated['nominal'][j]:>7.4f} "
            f"{simulated['uncertain'][j]:>7.4f} {spread[1, j]:>9.2e}"
        )
    print("\n".join(lines))
    print(
        f"degree={d.degree:g} (a1={1 + 2 * d.degree:g}), rho={d.rho[0]:.3g} "
        f"rad, sensors' sigma={d.sigma:.3g} rad; observer's slowest root "
        f"{d.slowest_pole:.4g} rad/s; settling to {tol:g} rad, verified "
        f"over {t_final:g} s at dt={args.dt:g} s"
    )
    verified = bool(np.all(np.isfinite(simulated["nominal"])) and ran)
    report = {
        "robot": robot.name,
        "controller": "ofidc",
        "settle": args.settle,
        "tol": args.tol,
        "dt": args.dt,
        "t_final": t_final,
        "noise": args.noise,
        "counts": args.counts,
        "mass_uncertainty": args.mass_uncertainty,
        "payload": args.payload,
        "gains": d.gains,
        "sensor_sigma": d.sigma,
        "inertia_ratio": d.inertia_ratio.tolist(),
        "slowest_observer_root": d.slowest_pole,
        "predicted_settling_time": d.law.predicted.tolist(),
        "verification_tol": tol,
        "simulated_settling_time": {
            k: [None if math.isinf(x) else float(x) for x in v]
            for k, v in simulated.items()
        },
        "noise_spread_linear": {
            "q": spread[0].tolist(),
            "v": spread[1].tolist(),
            "w": spread[2].tolist(),
        },
        "verified": verified,
    }
    out.write_text("gains.json", json.dumps(d.gains, indent=2) + "\n")
    out.write_text("design.json", json.dumps(report, indent=2) + "\n")
    if not verified:
        print(
            f"NOT verified: on the nominal robot a joint did not settle to "
            f"{tol:g} rad within {t_final:g} s under the stated sensors, or "
            f"the heavier robot's rollout failed"
        )
    return report


def _non_negative(text: str) -> float:
    import argparse

    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(
            f"must be a finite number >= 0; got {text!r}"
        )
    return value


def _counts(text: str) -> int:
    from ._options import positive_int

    return positive_int(text, " (counts per revolution)")
