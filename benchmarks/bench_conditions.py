"""Every condition on the engine: its cost, and its targets.

Usage (from a clone, after ``pip install ".[bench]"``)::

    python benchmarks/bench_conditions.py            # about 30 min
    python benchmarks/bench_conditions.py --quick    # a smoke test
    python benchmarks/bench_conditions.py --only stiff track
    python benchmarks/bench_conditions.py --only families \
        --families ideal ofidc_from_encoders --idle-only

Writes ``results/conditions-<date>T<time>.md`` and ``.json``. As in
``bench_engine.py``, every case of a group is timed round-robin, one
repeat each in turn, so that a ratio (the median of per-repeat ratios) is
taken between timings made under the same machine load. The groups:

* **families**: a 2 s rollout at 1 ms of each condition family, on the
  engine and on the NumPy path, on the Panda (7 joints, ABA) and the
  paper's arm (2, a mimic joint): the ideal loop (FIDC, exact sensing),
  sensors (16-bit encoders with noise, velocity from filtered
  differences), actuators (a 2-period delay and a rate limit),
  disturbances (a sine and a random multisine), the sampled-data laws
  (SampledFIDC, ImplicitCTSM), the damping compensation, and
  output-feedback FIDC from 12-bit encoders with noise (its homogeneous
  observer: positions only); against the ideal loop's bare C++ Pinocchio
  calls.
* **stiff**: the arms whose damping and friction the plant steps by
  exponential RK4 (xarm7, z1, Talos' arm), FIDC, on the engine, against
  the engine's explicit RK4 step on the same arm (the same model with its
  damping and friction set to zero: one explicit substep of the damped
  arm diverges, and the step's cost does not depend on their values).
* **track**: ``ftc track panda``'s rollout (its robot, reference, initial
  state and default FIDC wrapped in SampledDampingCompensation, built by
  the command's own functions) against plain FIDC's, both on the engine.
* **compare**: ``ftc compare``'s default run (``ftc compare --out DIR``,
  wall clock, a fresh process each) on the engine and with
  ``FTC_ENGINE=numpy``.
* **batch**: 64 Panda rollouts of 1 s, each with its own noise seed and a
  torque delay, on the engine's threads and on the NumPy path.

Each group except compare is timed idle and under load (two busy
processes, one per core, started here), or idle only (``--idle-only``:
on a machine others share, where the load is already there).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import _models  # noqa: E402
import numpy as np  # noqa: E402
from bench_engine import _ratio, _round_robin, busy  # noqa: E402
from run import _cpu  # noqa: E402

import finite_time_ctrl as ftc  # noqa: E402
from finite_time_ctrl import (  # noqa: E402
    actuators,
    disturbances,
    engine,
    sensors,  # noqa: E402
)
from finite_time_ctrl.controllers import (  # noqa: E402
    SampledDampingCompensation,
)

T_FINAL, DT = 2.0, 1e-3  # [s]
N_STEPS = round(T_FINAL / DT)
GROUPS = ("families", "stiff", "track", "compare", "batch")
#: The stiff arms, by load_robot name.
STIFF = ("xarm7", "z1", "talos_arm")


def _family_stages(robot) -> dict:
    """The stages of each condition family on ``robot``."""
    return {
        "ideal": {},
        "sensors": dict(
            sensor=[
                sensors.Encoders(robot, 2**16, noise=1e-5, seed=1),
                sensors.VelocityFromPositions(robot, 30.0),
            ]
        ),
        "actuators": dict(
            actuator=[
                actuators.TorqueDelay(robot, 2),
                actuators.TorqueRateLimit(robot, 2e3),
            ]
        ),
        "disturbances": dict(
            disturbance=[
                disturbances.TorqueDisturbance(robot, "sine", 0.5),
                disturbances.TorqueDisturbance(robot, "random", 0.2, seed=3),
            ]
        ),
        "sampled_fidc": dict(law=ftc.SampledFIDC),
        "implicit_ctsm": dict(law=ftc.ImplicitCTSM),
        "damping_compensation": dict(law=SampledDampingCompensation),
        "ofidc_from_encoders": dict(
            law=ftc.OutputFeedbackFIDC,
            sensor=sensors.Encoders(robot, 4096, noise=1e-5, seed=1),
        ),
    }


def _law_for(case, kind):
    gains = _models.paper_gains(case.robot)
    fidc = gains["FIDC"]
    if kind is None:
        return fidc
    if kind is SampledDampingCompensation:
        return SampledDampingCompensation(fidc)
    if kind is ftc.OutputFeedbackFIDC:
        return ftc.OutputFeedbackFIDC(
            case.robot, **ftc.OutputFeedbackFIDC.default_gains
        )
    if kind is ftc.ImplicitCTSM:
        return ftc.ImplicitCTSM(case.robot, **ftc.CTSM.default_gains)
    return ftc.SampledFIDC(case.robot, Kp=fidc.Kp, Kd=fidc.Kd, a1=0.5)


def family_cases(robot_name: str, engines=("cpp", "numpy"), only=None) -> dict:
    """Each family's rollout on each path; the ideal loop's bare calls.

    ``only``: the families to time (all if None).
    """
    case = _models.load(robot_name)
    families = _family_stages(case.robot)
    cases = {}
    for family, stages in families.items():
        if only is not None and family not in only:
            continue
        stages = dict(stages)
        ctrl = _law_for(case, stages.pop("law", None))
        for which in engines:

            def run(ctrl=ctrl, stages=stages, which=which):
                return ftc.simulate(
                    case.robot,
                    ctrl,
                    case.trajectory,
                    case.q0,
                    t_final=T_FINAL,
                    dt=DT,
                    engine=which,
                    **stages,
                )

            ro = run()
            assert ro.success and ro.engine == which, (family, ro.message)
            cases[f"{which}[{family}]"] = (run, N_STEPS)
    ro = ftc.simulate(
        case.robot,
        _law_for(case, None),
        case.trajectory,
        case.q0,
        t_final=T_FINAL,
        dt=DT,
        engine="cpp",
    )
    handle, bare = engine.dynamics(case.robot), engine.core().time_bare_calls
    cases["bare_cpp"] = (lambda: bare(handle, ro.q, ro.v, 1), N_STEPS)
    return cases


def stiff_cases(name: str) -> dict:
    """The exponential step of a stiff arm and the explicit one."""
    robot = ftc.load_robot(name)
    bare = ftc.load_robot(name)
    bare.damping = np.zeros(robot.nv)
    bare.coulomb_friction = np.zeros(robot.nv)
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    q0 = 0.5 * (lo + hi)
    traj = ftc.trajectories.Quintic(robot, q0, offset=0.3, duration=1.0)
    plant = ftc.PinocchioPlant(robot)
    assert plant.steps_exponentially(DT) and plant.substeps(DT) == 1
    explicit = ftc.PinocchioPlant(bare, 1)

    def run(plant, model, which="cpp"):
        ctrl = ftc.FIDC(model, Kp=50.0, Kd=25.0, a1=0.5)
        return lambda: ftc.simulate(
            plant, ctrl, traj, q0 + 0.05, t_final=T_FINAL, dt=DT, engine=which
        )

    for fn in (run(plant, robot), run(explicit, bare)):
        ro = fn()
        assert ro.success and ro.engine == "cpp", ro.message
    return {
        "exponential": (run(plant, robot), N_STEPS),
        "explicit": (run(explicit, bare), N_STEPS),
        "numpy exponential": (run(plant, robot, "numpy"), N_STEPS),
    }


def track_setup(robot="panda"):
    """``ftc track ROBOT``'s plant, law, reference and start, as it builds
    them (finite_time_ctrl.cli.track), and its settings."""
    from finite_time_ctrl.cli import get_argument_parser
    from finite_time_ctrl.cli import track as cli_track
    from finite_time_ctrl.cli._controller_options import build_controller
    from finite_time_ctrl.cli._reference import center_and_span, reference
    from finite_time_ctrl.cli._robot_options import load_cli_robot

    args = get_argument_parser().parse_args(["track", robot])
    model = load_cli_robot("track", args, args.robot, locked_joints=args.lock)
    center, span = center_and_span(model)
    trajectory = reference(args, model, center, span)
    q_ref0 = trajectory(trajectory.t_start).q
    plain = build_controller(args, model, q_ref0)
    default = cli_track._sampled_damping(args, model, plain)
    q0 = model.integrate(q_ref0, np.minimum(args.initial_offset, 0.25 * span))
    plant = cli_track._plant(args, model)
    kw = dict(t_final=args.t_final, dt=args.dt, saturate=args.saturate)
    return plant, plain, default, trajectory, q0, kw


def track_cases(robot="panda") -> dict:
    plant, plain, default, trajectory, q0, kw = track_setup(robot)
    assert isinstance(default, SampledDampingCompensation), default
    n = round(kw["t_final"] / kw["dt"])

    def run(ctrl):
        return lambda: ftc.simulate(plant, ctrl, trajectory, q0, **kw)

    for ctrl in (plain, default):
        ro = run(ctrl)()
        assert ro.engine == "cpp" and ro.success, ro.settings["engine_reason"]
    return {"default": (run(default), n), "plain_fidc": (run(plain), n)}


def compare_cases() -> dict:
    """``ftc compare``'s default run, in a fresh process, on each path."""
    ftc_cli = Path(sys.executable).with_name("ftc")

    def run(env):
        def one():
            with tempfile.TemporaryDirectory() as out:
                subprocess.run(
                    [str(ftc_cli), "compare", "--out", out + "/c", "--quiet"],
                    env={**os.environ, **env},
                    check=True,
                    stdout=subprocess.DEVNULL,
                )

        return one

    return {
        "engine": (run({"FTC_ENGINE": "auto"}), 1),
        "numpy": (run({"FTC_ENGINE": "numpy"}), 1),
    }


def batch_cases(n=64) -> dict:
    case = _models.load("panda")
    ctrl = _models.paper_gains(case.robot)["FIDC"]
    pipelines = [
        ftc.Pipeline(
            ctrl,
            sensor=sensors.Noise(case.robot, 1e-5, 1e-3, seed=i),
            actuator=actuators.TorqueDelay(case.robot, 1),
        )
        for i in range(n)
    ]
    q0 = case.q0 + 0.01 * np.random.default_rng(0).standard_normal(
        (n, case.robot.nq)
    )

    def run(which, n_threads):
        return lambda: ftc.simulate_batch(
            case.robot,
            pipelines,
            case.trajectory,
            q0,
            t_final=1.0,
            dt=DT,
            engine=which,
            n_threads=n_threads,
        )

    per = n * 1000
    return {
        "engine, threads=2": (run("cpp", 2), per),
        "engine, threads=1": (run("cpp", 1), per),
        "numpy, threads=1": (run("numpy", 1), per),
    }


def _medians(times) -> dict:
    return {k: statistics.median(v) for k, v in times.items()}


def measure(groups, repeat, min_time, families=None, loads=None) -> dict:
    out = {}
    for load_label, load in loads or (("idle", 0), ("under load", 2)):
        r = out.setdefault(load_label, {})
        with busy(load):
            if "families" in groups:
                r["families"] = {}
                for robot in ("panda", "paper_2dof"):
                    t = _round_robin(
                        family_cases(robot, only=families), repeat, min_time
                    )
                    fam = {}
                    for key in t:
                        if key == "bare_cpp" or not key.startswith("cpp"):
                            continue
                        name = key[4:-1]
                        fam[name] = {
                            "engine_us": statistics.median(t[key]) * 1e6,
                            "numpy_us": statistics.median(t[f"numpy[{name}]"])
                            * 1e6,
                            "numpy / engine": _ratio(t, f"numpy[{name}]", key),
                            "engine / bare_cpp": _ratio(t, key, "bare_cpp"),
                        }
                    r["families"][robot] = {
                        "bare_cpp_us": statistics.median(t["bare_cpp"]) * 1e6,
                        "families": fam,
                    }
                    print(robot, json.dumps(fam, indent=1), file=sys.stderr)
            if "stiff" in groups:
                r["stiff"] = {}
                for name in STIFF:
                    t = _round_robin(stiff_cases(name), repeat, min_time)
                    r["stiff"][name] = {
                        **{f"{k}_us": v * 1e6 for k, v in _medians(t).items()},
                        "exponential / explicit": _ratio(
                            t, "exponential", "explicit"
                        ),
                        "numpy exponential / exponential": _ratio(
                            t, "numpy exponential", "exponential"
                        ),
                    }
                    print(name, r["stiff"][name], file=sys.stderr)
            if "track" in groups:
                t = _round_robin(track_cases(), repeat, min_time)
                r["track"] = {
                    **{f"{k}_us": v * 1e6 for k, v in _medians(t).items()},
                    "default / plain_fidc": _ratio(t, "default", "plain_fidc"),
                }
                print("track", r["track"], file=sys.stderr)
            if "batch" in groups:
                t = _round_robin(batch_cases(), max(3, repeat // 2), min_time)
                r["batch"] = {
                    k: 1.0 / v for k, v in _medians(t).items()
                }  # robot-steps/s
                print("batch", r["batch"], file=sys.stderr)
    if "compare" in groups:
        t = _round_robin(compare_cases(), max(2, repeat // 3), 0.0)
        out["compare"] = {
            "engine_s": statistics.median(t["engine"]),
            "numpy_s": statistics.median(t["numpy"]),
            "numpy / engine": _ratio(t, "numpy", "engine"),
            "repeats": len(t["engine"]),
        }
        print("compare", out["compare"], file=sys.stderr)
    return out


def _verdict(ok):
    return "met" if ok else "**missed**"


def markdown(env, r) -> str:
    lines = [
        f"# Conditions on the engine, {env['date']}",
        "",
        f"- {env['cpu']}, {env['cores']} usable cores; pin "
        f"{env['pinocchio']}, commit {env['commit']}",
        f"- Load average before / after: {env['load_before']} / "
        f"{env['load_after']} (a shared machine)",
        f"- Medians of {env['repeat']} round-robin repeats of at least "
        f"{env['min_time']} s; ratios are medians of per-repeat ratios. "
        f"Command: `{env['command']}`",
        "",
    ]
    targets = []
    if "compare" in r:
        c = r["compare"]
        lines += [
            "## `ftc compare`'s default run (paper's arm, 182 rollouts of "
            "2 s, figures), wall clock",
            "",
            "| engine [s] | NumPy path [s] | NumPy / engine |",
            "|---|---|---|",
            f"| {c['engine_s']:.1f} | {c['numpy_s']:.1f} | "
            f"{c['numpy / engine']:.1f} |",
            "",
        ]
        targets.append(
            f"| `ftc compare`'s default run at least 5x faster than the "
            f"NumPy path | {c['numpy / engine']:.1f}x ({c['repeats']} "
            f"repeats) | {_verdict(c['numpy / engine'] >= 5)} |"
        )
    for load, r_load in ((k, v) for k, v in r.items() if k != "compare"):
        lines += [f"## {load}", ""]
        for robot, row in r_load.get("families", {}).items():
            lines += [
                f"### Condition families, {robot}, 2 s at 1 ms [us/step]",
                "",
                f"The ideal loop's bare C++ calls: {row['bare_cpp_us']:.2f} "
                "us/step.",
                "",
                "| family | engine | NumPy path | NumPy / engine | "
                "engine / bare C++ |",
                "|---|---|---|---|---|",
            ]
            for fam, f in row["families"].items():
                lines.append(
                    f"| {fam} | {f['engine_us']:.2f} | {f['numpy_us']:.1f} "
                    f"| {f['numpy / engine']:.1f} | "
                    f"{f['engine / bare_cpp']:.2f} |"
                )
            lines.append("")
        if "stiff" in r_load:
            lines += [
                "### Stiff arms, FIDC, 2 s at 1 ms [us/step]",
                "",
                "| arm | exponential (engine) | explicit RK4 (engine) | "
                "exponential / explicit | NumPy exponential | NumPy / "
                "engine |",
                "|---|---|---|---|---|---|",
            ]
            for name, s in r_load["stiff"].items():
                lines.append(
                    f"| {name} | {s['exponential_us']:.2f} | "
                    f"{s['explicit_us']:.2f} | "
                    f"{s['exponential / explicit']:.2f} | "
                    f"{s['numpy exponential_us']:.1f} | "
                    f"{s['numpy exponential / exponential']:.1f} |"
                )
                targets.append(
                    f"| {name} ({load}): exponential step at most 2x the "
                    f"engine's explicit RK4 step | "
                    f"{s['exponential / explicit']:.2f}x | "
                    f"{_verdict(s['exponential / explicit'] <= 2.0)} |"
                )
            lines.append("")
        if "track" in r_load:
            t = r_load["track"]
            lines += [
                "### `ftc track panda`'s rollout [us/step]",
                "",
                "| default (SampledDampingCompensation(FIDC)) | plain FIDC "
                "| ratio |",
                "|---|---|---|",
                f"| {t['default_us']:.2f} | {t['plain_fidc_us']:.2f} | "
                f"{t['default / plain_fidc']:.3f} |",
                "",
            ]
            targets.append(
                f"| `ftc track panda`'s default ({load}) at most 1.3x plain "
                f"FIDC's engine rollout | {t['default / plain_fidc']:.3f}x | "
                f"{_verdict(t['default / plain_fidc'] <= 1.3)} |"
            )
        if "batch" in r_load:
            lines += [
                "### 64 Panda rollouts of 1 s, noise and a torque delay each "
                "[robot-steps/s]",
                "",
                "| case | robot-steps/s |",
                "|---|---|",
                *(f"| {k} | {v:,.0f} |" for k, v in r_load["batch"].items()),
                "",
            ]
    lines += [
        "## Targets",
        "",
        "| target | measured | status |",
        "|---|---|---|",
        *targets,
    ]
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--min-time", type=float, default=0.2)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--only", nargs="+", choices=GROUPS, default=GROUPS)
    parser.add_argument(
        "--families",
        nargs="+",
        choices=sorted(_family_stages(ftc.load_robot("paper_2dof"))),
        default=None,
        help="the condition families to time (all by default)",
    )
    parser.add_argument(
        "--idle-only",
        action="store_true",
        help="time without the two busy processes of the 'under load' run",
    )
    parser.add_argument("--out", type=Path, default=HERE / "results")
    args = parser.parse_args(argv)
    if not engine.available():
        print(f"no engine: {engine.why_unavailable()}", file=sys.stderr)
        return 2
    if args.quick:
        args.repeat, args.min_time = 3, 0.05
    import pinocchio

    env = {
        "date": _dt.datetime.now(_dt.timezone.utc).strftime(
            "%Y-%m-%d %H:%M UTC"
        ),
        "cpu": _cpu(),
        "cores": len(os.sched_getaffinity(0)),
        "pinocchio": pinocchio.__version__,
        "commit": os.popen(f"git -C {HERE} rev-parse --short HEAD")
        .read()
        .strip(),
        "load_before": [round(x, 2) for x in os.getloadavg()],
        "repeat": args.repeat,
        "min_time": args.min_time,
        "command": "python benchmarks/bench_conditions.py"
        + (" --quick" if args.quick else "")
        + (
            ""
            if set(args.only) == set(GROUPS)
            else " --only " + " ".join(args.only)
        )
        + ("" if args.families is None else " --families ")
        + " ".join(args.families or ())
        + (" --idle-only" if args.idle_only else ""),
    }
    start = time.perf_counter()
    r = measure(
        set(args.only),
        args.repeat,
        args.min_time,
        families=args.families,
        loads=(("no added load", 0),) if args.idle_only else None,
    )
    env["seconds"] = round(time.perf_counter() - start)
    env["load_after"] = [round(x, 2) for x in os.getloadavg()]
    stem = "conditions-" + _dt.datetime.now(_dt.timezone.utc).strftime(
        "%Y-%m-%dT%H%M"
    )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"{stem}.json").write_text(
        json.dumps({"environment": env, "results": r}, indent=1)
    )
    (args.out / f"{stem}.md").write_text(markdown(env, r))
    print(f"wrote {args.out / stem}.md", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
