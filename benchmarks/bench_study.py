"""Throughput of a study against hand-arranged batches.

Run ``python benchmarks/bench_study.py`` (``--quick`` for a smoke run:
128 members of 0.2 s). It prints a Markdown report: a study of 1024
Panda members (1 s at 1 ms, FIDC over a 32 x 32 grid of a1 and Kp) on

- the best hand arrangement: 2 spawned processes, each one one-thread
  ``simulate_batch`` of half the members (the reference of the targets);
- the default local executor (processes, one per usable core);
- local executors of 1 and 2 workers and several chunk sizes;
- a 2-worker Dask ``LocalCluster`` (started before the clock);

then the cost model: robot-steps/s of one one-thread batch of 256 on one
core for the paper's arm, the UR5 and the Panda. Every wall time includes
starting the processes and loading the robot in each, as a user's run
does. Needs ``distributed`` (the ``test`` or ``cluster`` extra).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import datetime
import multiprocessing
import os
import platform
import sys
import time

import numpy as np

import finite_time_ctrl as ftc
from finite_time_ctrl.study import Factor, Study, run_study
from finite_time_ctrl.study.executors import ProcessExecutor

PANDA = {"locked_joints": ["panda_finger_joint1"]}
OFFSET = (0.5, -0.3, 0.4, -0.6, 0.3, 0.5, -0.4)  # [rad]


def panda_study(n_side, t_final):
    """FIDC over an n_side x n_side grid of (a1, Kp) on the Panda."""
    return Study(
        robot="panda",
        robot_options=PANDA,
        controllers={"fidc": {"Kp": 50.0, "Kd": 25.0, "a1": 0.5}},
        factors=(
            Factor("gain.a1", values=tuple(np.linspace(0.3, 0.8, n_side))),
            Factor("gain.Kp", values=tuple(np.linspace(20, 120, n_side))),
        ),
        trajectory={"kind": "quintic", "offset": OFFSET, "duration": 0.8},
        t_final=t_final,
        dt=1e-3,
        initial_offset=0.05,
    )


def _hand_batch(gains, t_final):
    """One worker of the hand arrangement: one one-thread batch."""
    panda = ftc.load_robot("panda", **PANDA)
    mid = 0.5 * (panda.lower_position_limit + panda.upper_position_limit)
    move = ftc.trajectories.Quintic(
        panda, mid, offset=np.array(OFFSET), duration=0.8
    )
    controllers = [ftc.FIDC(panda, Kp=kp, Kd=25.0, a1=a1) for a1, kp in gains]
    q0 = np.tile(move(0.0).q + 0.05, (len(gains), 1))
    rollouts = ftc.simulate_batch(
        panda, controllers, move, q0, t_final=t_final, dt=1e-3, throw=False
    )
    return sum(ro.success for ro in rollouts)


def time_hand(study, processes=2):
    members = study.members()
    gains = list(zip(members["gain.a1"], members["gain.Kp"]))
    halves = [gains[i::processes] for i in range(processes)]
    start = time.perf_counter()
    with cf.ProcessPoolExecutor(
        processes, mp_context=multiprocessing.get_context("spawn")
    ) as pool:
        ok = sum(pool.map(_hand_batch, halves, [study.t_final] * processes))
    assert ok == len(gains)
    return time.perf_counter() - start


def time_study(study, executor, chunk_size=None):
    start = time.perf_counter()
    table = run_study(study, executor, chunk_size=chunk_size, progress=False)
    seconds = time.perf_counter() - start
    assert table["success"].all()
    return seconds


def cost_model(t_final, n=256):
    rows = []
    for name, opts in (("paper_2dof", {}), ("ur5", {}), ("panda", PANDA)):
        robot = ftc.load_robot(name, **opts)
        mid = 0.5 * (robot.lower_position_limit + robot.upper_position_limit)
        move = ftc.trajectories.Quintic(
            robot, mid, offset=np.full(robot.nv, 0.3), duration=t_final
        )
        fidc = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
        q0 = np.tile(move(0.0).q + 0.05, (n, 1))
        start = time.perf_counter()
        ftc.simulate_batch(robot, fidc, move, q0, t_final=t_final, dt=1e-3)
        seconds = time.perf_counter() - start
        rows.append((name, robot.nv, n * round(t_final / 1e-3) / seconds))
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument(
        "--rounds", type=int, default=3, help="interleaved rounds (3)"
    )
    args = parser.parse_args(argv)
    n_side, t_final = (8, 0.2) if args.quick else (32, 1.0)
    study = panda_study(n_side, t_final)
    n = len(study.members())
    steps = n * round(t_final / 1e-3)
    load = os.getloadavg()

    def log(label, seconds):
        print(f"  {label}: {seconds:.2f} s", file=sys.stderr)
        return seconds

    # The targets: hand, default and Dask timed back to back in each
    # round, so that a machine shared with other work loads all three
    # alike; the ratio of each round is reported, and the best times.
    from distributed import Client, LocalCluster

    targets = {"hand": [], "default": [], "dask": []}
    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            host="127.0.0.1",
            processes=True,
            dashboard_address=None,
        ) as cluster,
        Client(cluster) as client,
    ):
        for r in range(args.rounds):
            targets["hand"].append(log(f"{r} hand", time_hand(study)))
            targets["default"].append(
                log(f"{r} default", time_study(study, None))
            )
            targets["dask"].append(log(f"{r} dask", time_study(study, client)))
    scaling = []
    for workers in (1, 2):
        for chunk in (64, 256, 512):
            seconds = time_study(study, ProcessExecutor(workers), chunk)
            scaling.append(
                (workers, chunk, log(f"{workers}x{chunk}", seconds))
            )
    costs = cost_model(t_final)

    cpu = platform.processor() or platform.machine()
    print(f"# Study throughput, {datetime.date.today().isoformat()}\n")
    print(
        f"{n} Panda members of {t_final:g} s at 1 ms ({steps:,} "
        f"robot-steps); {ProcessExecutor().workers} usable cores, {cpu}, "
        f"Python {platform.python_version()}, pin "
        f"{__import__('pinocchio').__version__}; load averages "
        f"{load[0]:.2f} before, {os.getloadavg()[0]:.2f} after; "
        f"{args.rounds} interleaved rounds.\n"
    )
    hand = np.array(targets["hand"])
    print(
        "| run | best wall [s] | best robot-steps/s | ratio to the hand "
        "run of the same round (median, min) |"
    )
    print("|---|---|---|---|")
    labels = {
        "hand": "hand: 2 processes x batch(N/2, 1 thread)",
        "default": "study, default local executor",
        "dask": "study, Dask LocalCluster, 2 workers",
    }
    for key, label in labels.items():
        t = np.array(targets[key])
        ratio = hand / t
        print(
            f"| {label} | {t.min():.2f} | {steps / t.min():,.0f} | "
            f"{np.median(ratio):.2f}, {ratio.min():.2f} |"
        )
    print("\n## Scaling with workers and chunk size (one run each)\n")
    print("| processes | chunk | wall [s] | robot-steps/s |")
    print("|---|---|---|---|")
    for workers, chunk, seconds in scaling:
        print(
            f"| {workers} | {chunk} | {seconds:.2f} | {steps / seconds:,.0f} |"
        )
    print("\n## Cost model: one one-thread batch of 256 on one core\n")
    print("| robot | nv | robot-steps/s per core |")
    print("|---|---|---|")
    for name, nv, rate in costs:
        print(f"| {name} | {nv} | {rate:,.0f} |")


if __name__ == "__main__":
    main()
