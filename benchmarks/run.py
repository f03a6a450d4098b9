"""Run the benchmarks and write ``results/<date>.md`` and ``.json``.

Usage (from a clone, after ``pip install -e ".[bench]"``)::

    python benchmarks/run.py            # the full run, a few minutes
    python benchmarks/run.py --quick    # fewer repeats, for a smoke test

Each ``bench_*.py`` module holds asv-style classes: ``params`` and
``param_names`` list the cases, ``setup(*params)`` prepares one, and each
``time_*`` method is one timed operation. This runner times every case
``--repeat`` times (each repeat calls the method often enough to last at
least ``--min-time`` seconds), keeps the median per call, divides by the
case's ``per`` (control steps, or robot-steps, per call) where it has one,
and computes the ratios the performance targets are stated in.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import importlib
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _versions() -> dict:
    import numpy
    import pinocchio

    import finite_time_ctrl

    out = {
        "python": platform.python_version(),
        "pinocchio": pinocchio.__version__,
        "numpy": numpy.__version__,
        "finite_time_ctrl": finite_time_ctrl.__version__,
    }
    try:
        import mujoco

        out["mujoco"] = mujoco.__version__
    except ImportError:
        out["mujoco"] = None
    try:
        out["git_commit"] = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=HERE,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        out["git_commit"] = None
    return out


def _calls(obj, method, params, min_time):
    """Return a zero-argument timer of ``obj.method`` and its call count."""
    fn = getattr(obj, method)
    fn(*params)  # warm-up (imports, caches, first-call costs)
    t0 = time.perf_counter()
    fn(*params)
    once = time.perf_counter() - t0
    number = max(1, int(min_time / max(once, 1e-9)))

    def timed():
        t0 = time.perf_counter()
        for _ in range(number):
            fn(*params)
        return (time.perf_counter() - t0) / number

    return timed


def _case(mod_name, cls_name, params, method):
    mod = importlib.import_module(mod_name)
    obj = getattr(mod, cls_name)()
    obj.setup(*params)
    return obj, method, params


def groups():
    """The timed groups: each a yardstick first, then what is compared.

    The cases of a group are timed round-robin, one repeat each in turn,
    so that a yardstick and the cases measured against it see the same
    machine load; a ratio is computed per repeat, and its median kept.
    """
    import _models
    import _mujoco_c
    import bench_batch
    import bench_peers

    out = []
    for robot in _models.NAMES:
        cases = [("bench_controller", "BareRnea", (robot,), "time_rnea")]
        for law in ("FIDC", "IDC", "CTSM", "CFPD+"):
            cases.append(
                (
                    "bench_controller",
                    "ControllerStep",
                    (robot, law),
                    "time_torques",
                )
            )
        cases.append(
            (
                "bench_controller",
                "ControllerStep",
                (robot, "FIDC"),
                "time_torque_checked",
            )
        )
        out.append((f"controller/{robot}", cases))
    for robot in _models.NAMES:
        out.append(
            (
                f"controller-batch/{robot}",
                [
                    ("bench_controller", "BareRnea", (robot,), "time_rnea"),
                    (
                        "bench_controller",
                        "BatchedControllerStep",
                        (robot, "FIDC", 256),
                        "time_batched_torque",
                    ),
                ],
            )
        )
    for robot in _models.NAMES:
        cases = [
            ("bench_rollout", "PinocchioFloor", (robot,), "time_floor"),
            ("bench_rollout", "Rollout", (robot,), "time_simulate"),
        ]
        if robot == "panda" and bench_peers.mujoco_available():
            cases.append(
                ("bench_peers", "MujocoPanda", (robot,), "time_mujoco")
            )
            if _mujoco_c.why_unavailable() is None:
                cases.append(
                    ("bench_peers", "MujocoPandaC", (robot,), "time_mujoco_c")
                )
        if robot == "paper_2dof":
            cases.append(
                ("bench_peers", "ClosedForm2Dof", (robot,), "time_closed_form")
            )
        out.append((f"rollout/{robot}", cases))
    cases = [
        (
            "bench_batch",
            "Sequential",
            (bench_batch.N_SEQUENTIAL,),
            "time_simulate_loop",
        )
    ]
    for n_threads in bench_batch.Batch.params[1]:
        for n in bench_batch.Batch.params[0]:
            cases.append(
                ("bench_batch", "Batch", (n, n_threads), "time_simulate_batch")
            )
            floor = ("BatchFloor", (n, n_threads), "time_batch_floor")
            cases.append(("bench_batch", *floor))
    out.append(("batch/panda", cases))
    return out


def run(repeat: int, min_time: float, only=None) -> list[dict]:
    """Time every group; return one record per case."""
    import bench_peers

    if not bench_peers.mujoco_available():
        print(
            "mujoco is not installed: its peers are skipped", file=sys.stderr
        )
    else:
        import _mujoco_c

        reason = _mujoco_c.why_unavailable()
        if reason is not None:
            print(f"MuJoCo's C loop is skipped: {reason}", file=sys.stderr)
    records = []
    for label, cases in groups():
        if only and not any(o in label for o in only):
            continue
        timers, pers = [], []
        for case in cases:
            obj, method, params = _case(*case)
            timers.append(_calls(obj, method, params, min_time))
            pers.append(getattr(obj, "per", 1))
        times = [[] for _ in cases]
        for _ in range(repeat):
            for i, timer in enumerate(timers):
                times[i].append(timer() / pers[i])
        for i, (mod_name, cls_name, params, method) in enumerate(cases):
            cls = getattr(importlib.import_module(mod_name), cls_name)
            ratios_ = [a / b for a, b in zip(times[i], times[0])]
            rec = {
                "group": label,
                "benchmark": f"{mod_name}.{cls_name}.{method}",
                "params": dict(zip(cls.param_names, params)),
                "per": pers[i],
                "repeats": repeat,
                "median_per_unit_s": statistics.median(times[i]),
                "min_per_unit_s": min(times[i]),
                "max_per_unit_s": max(times[i]),
                "median_ratio_to_yardstick": statistics.median(ratios_),
                "yardstick": cases[0][1] + "." + cases[0][3],
                "times_per_unit_s": times[i],
            }
            records.append(rec)
            print(
                f"{label:<22} {cls_name + '.' + method:<40} "
                f"{str(params):<24} "
                f"{rec['median_per_unit_s'] * 1e6:10.3f} us  "
                f"x{rec['median_ratio_to_yardstick']:.2f}",
                file=sys.stderr,
            )
    return records


def _find(records, benchmark, key="median_per_unit_s", **params):
    for r in records:
        if r["benchmark"].endswith(benchmark) and all(
            r["params"].get(k) == v for k, v in params.items()
        ):
            return r[key]
    return None


def _pair_ratio(records, a, b, **params):
    """Median over repeats of time(a) / time(b), two cases of one group."""
    ta = _find(records, a, "times_per_unit_s", **params)
    tb = _find(records, b, "times_per_unit_s", **params)
    if ta is None or tb is None:
        return None
    return statistics.median(x / y for x, y in zip(ta, tb))


#: The committed baseline the batch is compared with (no regression):
#: 256 Panda members, 1 thread, results/2026-12-13T0818.md.
BASELINE = {"report": "2026-12-13T0818", "robot_steps_per_s": 114_667}


def ratios(records) -> dict:
    """The figures the targets are stated in (see benchmarks/README.md).

    Every ``x_*`` ratio is the median of per-repeat ratios within one
    round-robin group, not a ratio of medians.
    """
    import _models
    import bench_batch

    R = "median_ratio_to_yardstick"
    out = {"controller": {}, "rollout": {}, "batch": {}, "peers": {}}
    for robot in _models.NAMES:
        rnea = _find(records, "BareRnea.time_rnea", robot=robot)
        row = {"rnea_us": rnea * 1e6}
        for law in ("FIDC", "IDC", "CTSM", "CFPD+"):
            name = "ControllerStep.time_torques"
            row[law] = {
                "us": _find(records, name, robot=robot, law=law) * 1e6,
                "x_rnea": _find(records, name, R, robot=robot, law=law),
            }
        name = "ControllerStep.time_torque_checked"
        row["FIDC"]["checked_us"] = (
            _find(records, name, robot=robot, law="FIDC") * 1e6
        )
        row["FIDC"]["checked_x_rnea"] = _find(
            records, name, R, robot=robot, law="FIDC"
        )
        row["FIDC"]["batched_256_us_per_member"] = (
            _find(
                records,
                "BatchedControllerStep.time_batched_torque",
                robot=robot,
            )
            * 1e6
        )
        row["FIDC"]["batched_256_x_rnea"] = _find(
            records,
            "BatchedControllerStep.time_batched_torque",
            R,
            robot=robot,
        )
        out["controller"][robot] = row
    for robot in _models.NAMES:
        sim = _find(records, "Rollout.time_simulate", robot=robot)
        floor = _find(records, "PinocchioFloor.time_floor", robot=robot)
        out["rollout"][robot] = {
            "nv": _models.load(robot).robot.nv,
            "step_us": sim * 1e6,
            "floor_us": floor * 1e6,
            "x_floor": _find(records, "Rollout.time_simulate", R, robot=robot),
            "overhead_us": (sim - floor) * 1e6,
        }
    seq = _find(records, "Sequential.time_simulate_loop")
    out["batch"]["sequential_robot_steps_per_s"] = 1.0 / seq
    for n_threads in bench_batch.Batch.params[1]:
        for n in bench_batch.Batch.params[0]:
            kw = {"n_members": n, "n_threads": n_threads}
            t = _find(records, "Batch.time_simulate_batch", **kw)
            x = _find(records, "Batch.time_simulate_batch", R, **kw)
            floor = _find(records, "BatchFloor.time_batch_floor", **kw)
            out["batch"][f"N={n}, threads={n_threads}"] = {
                "robot_steps_per_s": 1.0 / t,
                "us_per_robot_step": t * 1e6,
                "x_sequential": 1.0 / x,
                "pinocchio_floor_us_per_robot_step": floor * 1e6,
                "floor_robot_steps_per_s": 1.0 / floor,
                # Throughput over the bare calls' throughput, per repeat.
                "x_floor_throughput": _pair_ratio(
                    records,
                    "BatchFloor.time_batch_floor",
                    "Batch.time_simulate_batch",
                    **kw,
                ),
            }
    # Peers: timed in the rollout groups, as ratios to the same floor.
    for key, bench, robot in (
        ("mujoco_panda", "MujocoPanda.time_mujoco", "panda"),
        ("mujoco_panda_c", "MujocoPandaC.time_mujoco_c", "panda"),
        (
            "closed_form_2dof_floats",
            "ClosedForm2Dof.time_closed_form",
            "paper_2dof",
        ),
    ):
        t = _find(records, bench)
        if t is None:
            continue
        peer_x = _find(records, bench, R)
        ours_x = out["rollout"][robot]["x_floor"]
        out["peers"][key] = {
            "step_us": t * 1e6,
            "ours_step_us": out["rollout"][robot]["step_us"],
            "ours_over_peer": ours_x / peer_x,
        }
    if "mujoco_panda_c" in out["peers"]:
        import _mujoco_c

        out["peers"]["mujoco_panda_c"]["final_state_vs_python_loop"] = (
            _mujoco_c.agreement()
        )
    return out


def _verdict(ok):
    return "met" if ok else "**missed**"


def markdown(env, r) -> str:
    """Render the report."""
    lines = [
        f"# Benchmark results, {env['date']}",
        "",
        f"- CPU: {env['cpu']} ({env['cores']} usable cores)",
        f"- Python {env['versions']['python']}, Pinocchio "
        f"{env['versions']['pinocchio']}, NumPy {env['versions']['numpy']}"
        f", MuJoCo {env['versions']['mujoco']}",
        f"- finite_time_ctrl {env['versions']['finite_time_ctrl']} at "
        f"commit {env['versions']['git_commit']}",
        f"- Load average before / after: {env['load_before']} / "
        f"{env['load_after']} (a shared machine: other processes may have "
        "been running)",
        f"- Medians over {env['repeats']} repeats of at least "
        f"{env['min_time']} s each, timed round-robin within each group "
        "(a yardstick and what is compared with it), ratios the median of "
        f"per-repeat ratios; command: `{env['command']}`",
        "",
        "## 1. Controller step, as the loop calls it (reported)",
        "",
        "| robot | nv | rnea [us] | FIDC [us] | FIDC / rnea | IDC / rnea |"
        " CTSM / rnea | CFPD+ / rnea | FIDC.torque (checked) / rnea |"
        " batched FIDC, N=256, per member / rnea |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for robot, row in r["controller"].items():
        nv = r["rollout"][robot]["nv"]
        lines.append(
            f"| {robot} | {nv} | {row['rnea_us']:.2f} | "
            f"{row['FIDC']['us']:.2f} | {row['FIDC']['x_rnea']:.2f} | "
            f"{row['IDC']['x_rnea']:.2f} | {row['CTSM']['x_rnea']:.2f} | "
            f"{row['CFPD+']['x_rnea']:.2f} | "
            f"{row['FIDC']['checked_x_rnea']:.2f} | "
            f"{row['FIDC']['batched_256_x_rnea']:.2f} |"
        )
    lines.append("")
    lines += [
        "The law is NumPy on (N, nv) arrays plus one RNEA: on one row its "
        "cost is a dozen NumPy calls of about 0.3-0.5 us each, on 256 "
        "rows it is shared.",
        "",
        "## 2. Single rollout, 5 s at 1 ms, RK4, one sub-step, FIDC "
        "(target: Panda at most 3x its Pinocchio calls; the others "
        "reported)",
        "",
        "The floor is the Pinocchio calls of one step, timed bare from "
        "Python in the same run: 1 rnea + 4 aba (world convention), or "
        "1 rnea + 4 (crba + nonLinearEffects) for the mimic paper arm.",
        "",
        "| robot | nv | step [us] | floor [us] | step / floor | overhead "
        "[us] | target |",
        "|---|---|---|---|---|---|---|",
    ]
    for robot, row in r["rollout"].items():
        lines.append(
            f"| {robot} | {row['nv']} | {row['step_us']:.1f} | "
            f"{row['floor_us']:.1f} | {row['x_floor']:.2f} | "
            f"{row['overhead_us']:.1f} | "
            + (
                _verdict(row["x_floor"] <= 3.0)
                if robot == "panda"
                else "reported"
            )
            + " |"
        )
    lines += [
        "",
        "The overhead (step minus floor) is the Python and NumPy work of "
        "the loop; it is nearly independent of nv, while the floor grows "
        "with nv, so the ratio falls as robots grow.",
        "",
        "## 3. Batched rollouts, 256 Panda members, FIDC, 1 s at 1 ms "
        "(targets, 1 thread: at least 0.85x the throughput of its bare "
        "batched Pinocchio calls, and no regression against the "
        f"committed baseline {BASELINE['report']}, "
        f"{BASELINE['robot_steps_per_s']:,} robot-steps/s)",
        "",
        f"Sequential `simulate` loop: "
        f"{r['batch']['sequential_robot_steps_per_s']:,.0f} robot-steps/s."
        " The bare calls are 1 `rneaInParallel` + 4 `abaInParallel` per "
        "step on the same thread count, timed in the same group.",
        "",
        "| batch | robot-steps/s | bare calls [robot-steps/s] | "
        "/ bare calls | x sequential | target |",
        "|---|---|---|---|---|---|",
    ]
    for key, row in r["batch"].items():
        if not isinstance(row, dict):
            continue
        x = row["x_floor_throughput"]
        one = key.endswith("threads=1")
        verdict = (
            _verdict(
                x >= 0.85
                and row["robot_steps_per_s"]
                >= 0.95 * BASELINE["robot_steps_per_s"]
            )
            if one
            else "reported"
        )
        lines.append(
            f"| {key} | {row['robot_steps_per_s']:,.0f} | "
            f"{row['floor_robot_steps_per_s']:,.0f} | {x:.3f} | "
            f"{row['x_sequential']:.1f} | {verdict} |"
        )
    lines += [
        "",
        "No regression is read as at least 0.95x the baseline's "
        "throughput: two runs on this shared machine differ by about 5 %.",
    ]
    lines += [
        "",
        "## 4. Peers, the same computed-torque rollout (5 s, 1 ms, RK4)",
        "",
        "| peer | peer step [us] | our step [us] | ours / peer |",
        "|---|---|---|---|",
    ]
    names = {
        "mujoco_panda": "MuJoCo, loop in Python",
        "mujoco_panda_c": "MuJoCo, loop in C",
        "closed_form_2dof_floats": "closed-form Eq. (15) in Python floats",
    }
    for key, row in r["peers"].items():
        lines.append(
            f"| {names[key]} | {row['step_us']:.1f} | "
            f"{row['ours_step_us']:.1f} | {row['ours_over_peer']:.2f} |"
        )
    if any(k.startswith("mujoco") for k in r["peers"]):
        lines += [
            "",
            "MuJoCo: the Panda from its URDF (meshes stripped, fingers "
            "fixed), torque by `mj_inverse` held over `mj_step`. The loop "
            "in C is `benchmarks/peers/mujoco_loop.c`, built with `cc -O2` "
            "against the wheel's libmujoco and called once per rollout; "
            "it runs without the clock the Python bindings install in "
            "`mjcb_time`, as a C program does.",
        ]
    c = r["peers"].get("mujoco_panda_c", {})
    if "final_state_vs_python_loop" in c:
        lines.append(
            "Its final state differs from the Python loop's by "
            f"{c['final_state_vs_python_loop']:.2g} (largest |difference| "
            "of qpos, qvel after 5 s)."
        )
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9)
    parser.add_argument(
        "--min-time",
        type=float,
        default=0.1,
        help="seconds per repeat, at least one call",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="3 repeats of 0.05 s (a smoke test)",
    )
    parser.add_argument("--out", type=Path, default=HERE / "results")
    parser.add_argument(
        "--only",
        nargs="*",
        help="run only the groups whose label contains one of these"
        " (controller, rollout, batch, a robot name); no report is written",
    )
    parser.add_argument(
        "--render",
        type=Path,
        help="re-write the Markdown report of a results .json; no timing",
    )
    args = parser.parse_args(argv)
    if args.render:
        data = json.loads(args.render.read_text())
        args.render.with_suffix(".md").write_text(
            markdown(data["environment"], data["ratios"])
        )
        return
    if args.quick:
        args.repeat, args.min_time = 3, 0.05
    env = {
        "date": _dt.datetime.now(_dt.timezone.utc).strftime(
            "%Y-%m-%d %H:%M UTC"
        ),
        "cpu": _cpu(),
        "cores": len(os.sched_getaffinity(0))
        if hasattr(os, "sched_getaffinity")
        else os.cpu_count(),
        "versions": _versions(),
        "load_before": [round(x, 2) for x in os.getloadavg()],
        "repeats": args.repeat,
        "min_time": args.min_time,
        "command": "python benchmarks/run.py"
        + (" --quick" if args.quick else "")
        + (
            ""
            if args.repeat == 9 or args.quick
            else f" --repeat {args.repeat}"
        ),
    }
    records = run(args.repeat, args.min_time, args.only)
    if args.only:
        return
    env["load_after"] = [round(x, 2) for x in os.getloadavg()]
    r = ratios(records)
    args.out.mkdir(parents=True, exist_ok=True)
    # One report per run: a second run on the same day is a new file.
    stem = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H%M")
    (args.out / f"{stem}.json").write_text(
        json.dumps(
            {"environment": env, "ratios": r, "records": records}, indent=1
        )
    )
    (args.out / f"{stem}.md").write_text(markdown(env, r))
    print(f"wrote {args.out / stem}.md and .json", file=sys.stderr)


if __name__ == "__main__":
    main()
