"""The compiled engine against its yardsticks and peers, as ratios.

Usage (from a clone, after ``pip install ".[bench]"``, and ``pip install
drake`` for the Drake peers where Drake has wheels)::

    python benchmarks/bench_engine.py            # a few minutes
    python benchmarks/bench_engine.py --quick    # a smoke test

Writes ``results/engine-<date>T<time>.md`` and ``.json``. Every case of a
group is timed round-robin, one repeat each in turn, so that the cases and
their yardsticks see the same machine load; a ratio is the median of the
per-repeat ratios. The groups:

* **single**: one 5 s rollout at 1 ms (RK4, one substep, FIDC) on the
  engine, against the same Pinocchio calls made bare in C++ (one RNEA and
  four ABA per step, or CRBA + NLE for the mimic paper arm; the engine's
  ``time_bare_calls``, compiled with the engine's flags, at the rollout's
  own states), the same calls made from Python, the NumPy path, and
  MuJoCo's loop in Python and in C for the same computed-torque rollout;
  on the Panda also Drake (``bench_drake``, skipped without ``pydrake``):
  the same FIDC rollout on Drake's continuous plant with the loop in
  Python, and Drake's own C++ diagram (IDC on a discrete plant, another
  rollout).
* **laws**: the same Panda rollout with each built-in law (FIDC, IDC,
  CTSM, CFPD+, PID) on the engine, each against its own bare calls (the
  law's RNEA, and CFPD+'s Coriolis matrix, plus the plant's ABA).
* **batch**: 256 Panda rollouts of 1 s on the engine, one thread and two,
  idle and under load (two busy processes started here, one per core).
"""

from __future__ import annotations

import argparse
import contextlib
import datetime as _dt
import json
import multiprocessing as mp
import os
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import _models  # noqa: E402
import bench_batch  # noqa: E402
import bench_drake  # noqa: E402
import bench_peers  # noqa: E402
import bench_rollout  # noqa: E402
from run import _cpu  # noqa: E402

import finite_time_ctrl as ftc  # noqa: E402
from finite_time_ctrl import engine  # noqa: E402

T_FINAL, DT = 5.0, 1e-3  # [s]
N_STEPS = round(T_FINAL / DT)
N_BATCH = 256


def _timer(fn, per, min_time):
    """A zero-argument timer of ``fn`` returning seconds per unit."""
    fn()
    t0 = time.perf_counter()
    fn()
    number = max(1, int(min_time / max(time.perf_counter() - t0, 1e-9)))

    def timed():
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        return (time.perf_counter() - t0) / number / per

    return timed


def _round_robin(cases: dict, repeat: int, min_time: float) -> dict:
    timers = {k: _timer(fn, per, min_time) for k, (fn, per) in cases.items()}
    times = {k: [] for k in cases}
    for _ in range(repeat):
        for k, timer in timers.items():
            times[k].append(timer())
    return times


def _ratio(times, a, b):
    """Median over repeats of time(a) / time(b)."""
    return statistics.median(x / y for x, y in zip(times[a], times[b]))


def single_cases(robot: str) -> dict:
    """The timed operations of one rollout on ``robot``."""
    case = _models.load(robot)
    ctrl = _models.paper_gains(case.robot)["FIDC"]

    def run(which):
        return ftc.simulate(
            case.robot,
            ctrl,
            case.trajectory,
            case.q0,
            t_final=T_FINAL,
            dt=DT,
            engine=which,
        )

    ro = run("cpp")
    assert ro.engine == "cpp", ro.engine
    handle = engine.dynamics(case.robot)
    bare = engine.core().time_bare_calls
    floor = bench_rollout.PinocchioFloor()
    floor.setup(robot)
    cases = {
        "engine": (lambda: run("cpp"), N_STEPS),
        "bare_cpp": (lambda: bare(handle, ro.q, ro.v, 1), N_STEPS),
        "bare_python": (lambda: floor.time_floor(robot), N_STEPS),
        "numpy": (lambda: run("numpy"), N_STEPS),
    }
    if robot == "panda" and bench_peers.mujoco_available():
        peer = bench_peers.MujocoPanda()
        peer.setup(robot)
        cases["mujoco_python"] = (lambda: peer.time_mujoco(robot), N_STEPS)
        import _mujoco_c

        if _mujoco_c.why_unavailable() is None:
            c_peer = bench_peers.MujocoPandaC()
            c_peer.setup(robot)  # checks it agrees with the Python loop
            cases["mujoco_c"] = (lambda: c_peer.time_mujoco_c(robot), N_STEPS)
        else:
            print(
                f"MuJoCo C loop: {_mujoco_c.why_unavailable()}",
                file=sys.stderr,
            )
    if robot == "panda":
        cases.update(_drake_cases(robot))
    return cases


#: The built-in laws with an engine twin, by CLI name.
LAWS = ("fidc", "idc", "ctsm", "cfpd", "pid")


def law_cases(robot: str = "panda") -> dict:
    """Each built-in law's rollout on the engine and its bare calls."""
    case = _models.load(robot)
    handle = engine.dynamics(case.robot)
    bare = engine.core().time_bare_calls
    cases = {}
    for name in LAWS:
        cls = ftc.registry.of("law").get(name)
        ctrl = cls(case.robot, **cls.default_gains_for(case.robot, case.q0))

        def run(ctrl=ctrl):
            return ftc.simulate(
                case.robot,
                ctrl,
                case.trajectory,
                case.q0,
                t_final=T_FINAL,
                dt=DT,
                engine="cpp",
            )

        ro = run()
        assert ro.engine == "cpp" and ro.success, (name, ro.message)
        coriolis = name == "cfpd"
        cases[f"engine[{name}]"] = (run, N_STEPS)
        cases[f"bare_cpp[{name}]"] = (
            lambda ro=ro, c=coriolis: bare(handle, ro.q, ro.v, 1, c),
            N_STEPS,
        )
    return cases


def _drake_cases(robot: str) -> dict:
    """Drake's Python loop and C++ diagram, or none (on stderr, why)."""
    reason = bench_drake.why_unavailable()
    if reason is not None:
        print(f"Drake peers skipped: {reason}", file=sys.stderr)
        return {}
    diff, tol, delta = bench_drake.agreement()
    print(
        f"drake_python's final state is {diff:.3g} from simulate's "
        f"(tolerance {tol:.3g}, from a one-state model difference of "
        f"{delta:.3g} rad/s^2)",
        file=sys.stderr,
    )
    assert diff <= tol, (diff, tol)
    py, diagram = bench_drake.DrakePython(), bench_drake.DrakeDiagram()
    py.setup(robot)
    diagram.setup(robot)
    return {
        "drake_python": (lambda: py.time_drake_python(robot), N_STEPS),
        "drake_diagram": (lambda: diagram.time_drake_diagram(robot), N_STEPS),
    }


def batch_cases() -> dict:
    case = _models.load("panda")
    ctrl = _models.paper_gains(case.robot)["FIDC"]
    q0 = bench_batch._initial_states(case, N_BATCH)
    n_steps = round(bench_batch.T_FINAL / bench_batch.DT)

    def run(n_threads, which="cpp"):
        return lambda: ftc.simulate_batch(
            case.robot,
            ctrl,
            case.trajectory,
            q0,
            t_final=bench_batch.T_FINAL,
            dt=bench_batch.DT,
            n_threads=n_threads,
            engine=which,
        )

    per = N_BATCH * n_steps
    return {
        "threads=1": (run(1), per),
        "threads=2": (run(2), per),
        "default": (run(None), per),
        "numpy, threads=1": (run(1, "numpy"), per),
    }


def _spin(stop):
    while not stop.is_set():
        sum(i * i for i in range(10_000))


@contextlib.contextmanager
def busy(n):
    """Keep ``n`` processes busy on the machine for the duration."""
    stop = mp.Event()
    procs = [mp.Process(target=_spin, args=(stop,)) for _ in range(n)]
    for p in procs:
        p.start()
    try:
        time.sleep(0.5)
        yield
    finally:
        stop.set()
        for p in procs:
            p.join()


def measure(repeat, min_time):
    out = {"single": {}, "batch": {}}
    if bench_drake.why_unavailable() is None:
        diff, tol, delta = bench_drake.agreement()
        out["drake_agreement"] = {
            "diff": diff,
            "tolerance": tol,
            "one_state_delta": delta,
        }
    for robot in ("panda", "paper_2dof", "ur5"):
        times = _round_robin(single_cases(robot), repeat, min_time)
        row = {k: statistics.median(v) * 1e6 for k, v in times.items()}
        row = {"us_per_step": row, "x": {}}
        for k in times:
            row["x"][f"{k} / bare_cpp"] = _ratio(times, k, "bare_cpp")
            row["x"][f"{k} / engine"] = _ratio(times, k, "engine")
        out["single"][robot] = row
        print(robot, json.dumps(row, indent=1), file=sys.stderr)
    times = _round_robin(law_cases(), repeat, min_time)
    out["laws"] = {
        name: {
            "engine_us": statistics.median(times[f"engine[{name}]"]) * 1e6,
            "bare_cpp_us": statistics.median(times[f"bare_cpp[{name}]"])
            * 1e6,
            "x": _ratio(times, f"engine[{name}]", f"bare_cpp[{name}]"),
        }
        for name in LAWS
    }
    print("laws", json.dumps(out["laws"], indent=1), file=sys.stderr)
    for label, load in (("idle", 0), ("under load (2 busy processes)", 2)):
        with busy(load):
            times = _round_robin(batch_cases(), max(3, repeat // 2), min_time)
        row = {
            k: {"robot_steps_per_s": 1.0 / statistics.median(v)}
            for k, v in times.items()
        }
        row["threads=2 / (2 x threads=1)"] = 0.5 * _ratio(
            times, "threads=1", "threads=2"
        )
        out["batch"][label] = row
        print(label, json.dumps(row, indent=1), file=sys.stderr)
    return out


def _verdict(ok):
    return "met" if ok else "**missed**"


def markdown(env, r) -> str:
    s = r["single"]
    panda, arm = s["panda"], s["paper_2dof"]
    lines = [
        f"# Engine benchmark, {env['date']}",
        "",
        f"- {env['cpu']}, {env['cores']} usable cores; pin "
        f"{env['pinocchio']}, MuJoCo {env['mujoco']}, Drake "
        f"{env['drake']}, commit "
        f"{env['commit']}",
        f"- Load average before / after: {env['load_before']} / "
        f"{env['load_after']} (a shared machine)",
        f"- Medians of {env['repeat']} round-robin repeats of at least "
        f"{env['min_time']} s; ratios are medians of per-repeat ratios. "
        f"Command: `{env['command']}`",
        "",
        "## Single rollout: 5 s at 1 ms, RK4, one substep, FIDC",
        "",
        "| robot | engine [us/step] | bare C++ calls | bare calls from "
        "Python | NumPy path | engine / bare C++ | NumPy / engine |",
        "|---|---|---|---|---|---|---|",
    ]
    for robot, row in s.items():
        u, x = row["us_per_step"], row["x"]
        lines.append(
            f"| {robot} | {u['engine']:.2f} | {u['bare_cpp']:.2f} | "
            f"{u['bare_python']:.2f} | {u['numpy']:.1f} | "
            f"{x['engine / bare_cpp']:.3f} | {x['numpy / engine']:.1f} |"
        )
    px = panda["x"]
    lines += [
        "",
        "| target | measured | status |",
        "|---|---|---|",
        f"| Panda on the engine: at most 1.15x its bare C++ calls | "
        f"{px['engine / bare_cpp']:.3f}x | "
        f"{_verdict(px['engine / bare_cpp'] <= 1.15)} |",
        f"| paper arm on the engine: at most 1.2x its bare C++ calls | "
        f"{arm['x']['engine / bare_cpp']:.3f}x | "
        f"{_verdict(arm['x']['engine / bare_cpp'] <= 1.2)} |",
    ]
    if "mujoco_python / engine" in px:
        lines.append(
            f"| Panda: at least 2x faster than MuJoCo's Python loop | "
            f"{px['mujoco_python / engine']:.2f}x | "
            f"{_verdict(px['mujoco_python / engine'] >= 2.0)} |"
        )
    if "mujoco_c / engine" in px:
        lines.append(
            f"| Panda: faster than MuJoCo's C loop | "
            f"{px['mujoco_c / engine']:.2f}x | "
            f"{_verdict(px['mujoco_c / engine'] > 1.0)} |"
        )
    lines += ["", "Peers as ratios to the engine (Panda):", ""]
    agree = r.get("drake_agreement", {})
    notes = {
        "drake_python": " (the same FIDC rollout: Drake's continuous "
        "plant, RK4 in Python; final state "
        f"{agree.get('diff', float('nan')):.2g} from the engine's, "
        f"tolerance {agree.get('tolerance', float('nan')):.2g})",
        "drake_diagram": " (not the same rollout: Drake's "
        "InverseDynamicsController, i.e. IDC, on a discrete plant at 1 ms, "
        "all C++ under Drake's Simulator)",
    }
    for k in (
        "bare_python",
        "numpy",
        "mujoco_python",
        "mujoco_c",
        "drake_python",
        "drake_diagram",
    ):
        if k in panda["us_per_step"]:
            lines.append(
                f"- {k}: {panda['us_per_step'][k]:.2f} us/step, "
                f"{px[k + ' / engine']:.2f}x the engine{notes.get(k, '')}"
            )
    lines += [
        "",
        "## Every built-in law on the engine, Panda, 5 s at 1 ms",
        "",
        "Each law's rollout against its own bare C++ calls: its RNEA (and "
        "CFPD+'s Coriolis matrix) and the plant's four ABA per step.",
        "",
        "| law | engine [us/step] | bare C++ calls | engine / bare C++ "
        "| target <= 1.15 |",
        "|---|---|---|---|---|",
    ]
    for name, row in r["laws"].items():
        lines.append(
            f"| {name} | {row['engine_us']:.2f} | {row['bare_cpp_us']:.2f} "
            f"| {row['x']:.3f} | {_verdict(row['x'] <= 1.15)} |"
        )
    lines += [
        "",
        f"## Batch: {N_BATCH} Panda rollouts of 1 s at 1 ms, FIDC",
        "",
        "| machine | threads | robot-steps/s |",
        "|---|---|---|",
    ]
    for label, row in r["batch"].items():
        for k, v in row.items():
            if isinstance(v, dict):
                lines.append(
                    f"| {label} | {k} | {v['robot_steps_per_s']:,.0f} |"
                )
    idle = r["batch"]["idle"]
    best = max(
        idle["threads=2"]["robot_steps_per_s"],
        idle["default"]["robot_steps_per_s"],
    )
    eff = idle["threads=2 / (2 x threads=1)"]
    lines += [
        "",
        "| target | measured | status |",
        "|---|---|---|",
        f"| at least 220,000 robot-steps/s on 2 cores | {best:,.0f} | "
        f"{_verdict(best >= 220_000)} |",
        f"| two threads at least 0.85 x 2 x one thread | {eff:.3f} | "
        f"{_verdict(eff >= 0.85)} |",
    ]
    return "\n".join(lines) + "\n"


def _drake_version() -> str:
    import importlib.metadata

    try:
        return importlib.metadata.version("drake")
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--min-time", type=float, default=0.2)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", type=Path, default=HERE / "results")
    args = parser.parse_args(argv)
    if not engine.available():
        print(f"no engine: {engine.why_unavailable()}", file=sys.stderr)
        return 2
    if args.quick:
        args.repeat, args.min_time = 3, 0.05
    import mujoco
    import pinocchio

    env = {
        "date": _dt.datetime.now(_dt.timezone.utc).strftime(
            "%Y-%m-%d %H:%M UTC"
        ),
        "cpu": _cpu(),
        "cores": len(os.sched_getaffinity(0)),
        "pinocchio": pinocchio.__version__,
        "mujoco": mujoco.__version__,
        "drake": _drake_version(),
        "commit": os.popen(f"git -C {HERE} rev-parse --short HEAD")
        .read()
        .strip(),
        "load_before": [round(x, 2) for x in os.getloadavg()],
        "repeat": args.repeat,
        "min_time": args.min_time,
        "command": "python benchmarks/bench_engine.py"
        + (" --quick" if args.quick else ""),
    }
    r = measure(args.repeat, args.min_time)
    env["load_after"] = [round(x, 2) for x in os.getloadavg()]
    stem = "engine-" + _dt.datetime.now(_dt.timezone.utc).strftime(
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
