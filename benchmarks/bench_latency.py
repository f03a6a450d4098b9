"""Latency of one call in a user's 1 kHz loop: `torque()`, `ControlLoop.step`.

Usage (from a clone, after ``pip install -e ".[bench]"``)::

    python benchmarks/bench_latency.py                 # 100 000 calls each
    python benchmarks/bench_latency.py --calls 10000   # a quicker look
    python benchmarks/bench_latency.py --load 2        # beside 2 busy loops

For the paper's arm, a UR5 and the Panda (``_models.py``), every call of
the checked single-state ``torque()`` of FIDC, IDC and PID, and of
``ControlLoop.step`` (FIDC and PID with the final saturation, the
reference sampled inside, on the engine and on NumPy), is timed on its own
with ``time.perf_counter_ns`` (after 1000 warm-up calls), and a bare
``pin.rnea`` the same way as the yardstick. ``--load N`` starts N
processes that spin on a core each for the whole run (and stops them), to
show the tail under load. A hard real-time loop
cares about the tail, not the mean, so the report gives p50, p99 and the
maximum of the individual calls, and p50 over rnea's p50 (comparable
across machines). The cases of one robot are timed round-robin in blocks
of 1000 calls, so each sees the same machine load. The garbage collector
stays on, as in a user's process. The Markdown table goes to stdout;
``benchmarks/results/latency-<date>.md`` keeps one committed run.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import itertools
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import _models  # noqa: E402
import run  # noqa: E402  (the environment helpers of the main runner)

import finite_time_ctrl as ftc  # noqa: E402

ROBOTS = ("paper_2dof", "ur5", "panda")
DT = 1e-3  # the ControlLoop's period [s]
WARMUP = 1000  # calls per case before timing
BLOCK = 1000  # calls per case per round-robin turn


def cases(name: str) -> dict:
    """Return ``{label: zero-argument call}`` for robot ``name``."""
    case = _models.load(name)
    robot = case.robot
    n = robot.nv
    kp = np.linspace(50.0, 40.0, n)  # [1/s^2]
    kd = np.linspace(25.0, 20.0, n)  # [1/s]
    ref = case.trajectory(1.234)
    q, v = case.q0, np.full(n, 0.3)
    args = (q, v, ref.q, ref.v, ref.a)
    fidc = ftc.FIDC(robot, Kp=kp, Kd=kd, a1=0.5)
    idc = ftc.IDC(robot, Kp=kp, Kd=kd)
    pid = ftc.PID(robot, Kp=kp, Ki=100.0, Kd=kd)
    state = pid.init_state(1)  # built once, as outside a user's loop
    model = robot.model
    data = model.createData()
    a = np.full(n, 0.1)
    out = {
        "rnea": lambda: pin.rnea(model, data, q, v, a),
        "FIDC": lambda: fidc.torque(*args),
        "IDC": lambda: idc.torque(*args),
        "PID": lambda: pid.torque(*args, state=state),
    }
    for law in (fidc, pid):
        for engine in ("cpp", "numpy"):
            loop = ftc.ControlLoop(law, case.trajectory, dt=DT, engine=engine)
            label = f"ControlLoop.step {type(law).__name__} ({engine})"
            out[label] = _stepper(loop, q, v)
    return out


def _stepper(loop, q, v):
    """Return a call of ``loop.step`` at the next instant each time."""
    instants = itertools.count()
    dt = loop.dt

    def step():
        return loop.step(next(instants) * dt, q, v)

    return step


def time_calls(calls: dict, n_calls: int) -> dict:
    """Return ``{label: int64 array of n_calls durations [ns]}``."""
    clock = time.perf_counter_ns
    out = {label: np.empty(n_calls, dtype=np.int64) for label in calls}
    for fn in calls.values():
        for _ in range(WARMUP):
            fn()
    for start in range(0, n_calls, BLOCK):
        stop = min(start + BLOCK, n_calls)
        for label, fn in calls.items():
            buf = out[label]
            for i in range(start, stop):
                t0 = clock()
                fn()
                buf[i] = clock() - t0
    return out


def clock_overhead_ns(n: int = 100_000) -> float:
    """Median of two back-to-back ``perf_counter_ns`` reads [ns]."""
    clock = time.perf_counter_ns
    buf = np.empty(n, dtype=np.int64)
    for i in range(n):
        t0 = clock()
        buf[i] = clock() - t0
    return float(np.median(buf))


def markdown(env: dict, rows: list, n_calls: int) -> str:
    """Return the report: a header and one table."""
    v = env["versions"]
    lines = [
        f"# Latency of one call in a user's loop, {env['date']}",
        "",
        f"- `python benchmarks/bench_latency.py --calls {n_calls}"
        f"{' --load ' + str(env['load']) if env['load'] else ''}` at "
        f"commit {v['git_commit']}",
        f"- {env['load']} busy processes (`--load`) spinning beside it"
        if env["load"]
        else "- no busy processes started (`--load 0`)",
        f"- CPU: {env['cpu']} ({env['cores']} usable cores, shared)",
        f"- Python {v['python']}, Pinocchio {v['pinocchio']}, NumPy "
        f"{v['numpy']}, finite_time_ctrl {v['finite_time_ctrl']}",
        f"- load averages (1, 5, 15 min): {env['load_before']} before, "
        f"{env['load_after']} after",
        f"- {n_calls} individually timed calls per case after {WARMUP} "
        f"warm-up calls, round-robin in blocks of {BLOCK}; garbage "
        f"collector on; `perf_counter_ns` read-to-read overhead "
        f"{env['clock_ns']:.0f} ns (included)",
        "",
        "- `ControlLoop.step` samples its reference 256 periods at a "
        "time: one call in 256 pays for it (the trajectory's evaluation in "
        "NumPy: in p99.9 and the max, not p99)",
        "",
        "| robot | nv | call | p50 [µs] | p99 [µs] | p99.9 [µs] "
        "| max [µs] | p50 / rnea p50 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['robot']} | {r['nv']} | {r['call']} | {r['p50']:.1f} "
            f"| {r['p99']:.1f} | {r['p999']:.1f} | {r['max']:.0f} "
            f"| {r['ratio']:.1f} |"
        )
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    """Time every case and print the Markdown report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=100_000)
    parser.add_argument(
        "--out",
        type=Path,
        help="also write the report to this file (a folder: "
        "latency-<date>T<time>.md in it)",
    )
    parser.add_argument(
        "--load",
        type=int,
        default=0,
        help="busy processes to run beside the timing (default 0)",
    )
    opts = parser.parse_args(argv)
    if opts.calls < 1:
        parser.error(f"--calls must be >= 1; got {opts.calls}")
    if opts.load < 0:
        parser.error(f"--load must be >= 0; got {opts.load}")
    busy = [
        subprocess.Popen([sys.executable, "-c", "while True: pass"])
        for _ in range(opts.load)
    ]
    try:
        report = _report(opts, busy)
    finally:
        for p in busy:
            p.kill()
            p.wait()
    print(report, end="")
    if opts.out is not None:
        out = opts.out
        if out.is_dir():
            stamp = _dt.datetime.now(_dt.timezone.utc).strftime(
                "%Y-%m-%dT%H%M"
            )
            out = out / f"latency-{stamp}.md"
        tmp = out.with_name(out.name + ".tmp")
        tmp.write_text(report)
        tmp.replace(out)  # whole or not at all
        print(f"wrote {out}", file=sys.stderr)
    return 0


def _report(opts, busy) -> str:
    """Time every case (beside the ``busy`` processes); return the report."""
    env = {
        "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%MZ"),
        "cpu": run._cpu(),
        "cores": len(os.sched_getaffinity(0))
        if hasattr(os, "sched_getaffinity")
        else os.cpu_count(),
        "versions": run._versions(),
        "load_before": [round(x, 2) for x in os.getloadavg()],
        "clock_ns": clock_overhead_ns(),
        "load": len(busy),
    }
    rows = []
    for name in ROBOTS:
        times = time_calls(cases(name), opts.calls)
        nv = _models.load(name).robot.nv
        base = np.percentile(times["rnea"], 50)
        for label, ns in times.items():
            p50, p99, p999 = np.percentile(ns, [50, 99, 99.9])
            rows.append(
                {
                    "robot": name,
                    "nv": nv,
                    "call": "`pin.rnea`" if label == "rnea" else label,
                    "p50": p50 / 1e3,
                    "p99": p99 / 1e3,
                    "p999": p999 / 1e3,
                    "max": ns.max() / 1e3,
                    "ratio": p50 / base,
                }
            )
    env["load_after"] = [round(x, 2) for x in os.getloadavg()]
    return markdown(env, rows, opts.calls)


if __name__ == "__main__":
    sys.exit(main())
