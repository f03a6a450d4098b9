"""Memory of a study's chunk against the member memory model.

Run ``python benchmarks/bench_study_memory.py``. Each chunk size runs in
a fresh spawned process, as a worker would: load the Panda (fingers
locked), run a warm-up chunk of 2 members, note the resident memory,
run one chunk of N members of 1 s at 1 ms (in-process executor: one
batch), and take the peak resident memory (``ru_maxrss``). It prints a
Markdown table: the memory a chunk adds over the warm worker, per member,
against :func:`finite_time_ctrl.study._sizing.member_bytes`, the model
the workers size their batches with.
"""

from __future__ import annotations

import concurrent.futures as cf
import datetime
import multiprocessing
import platform
import resource

PANDA = {"locked_joints": ["panda_finger_joint1"]}


def _study(n, t_final=1.0):
    from finite_time_ctrl.study import Study

    return Study(
        robot="panda",
        robot_options=PANDA,
        controllers={"fidc": {"Kp": 50.0, "Kd": 25.0, "a1": 0.5}},
        trajectory={"kind": "quintic", "offset": 0.3, "duration": 0.8},
        t_final=t_final,
        dt=1e-3,
        seeds=n,
        initial_offset=0.05,
    )


def _resident() -> int:
    from finite_time_ctrl.study._sizing import _resident

    return _resident()


def _measure(n):
    from finite_time_ctrl.study import run_study

    run_study(_study(2), "in-process", progress=False)
    warm = _resident()
    run_study(_study(n), "in-process", chunk_size=n, progress=False)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return warm, peak


def main():
    from finite_time_ctrl.study._sizing import member_bytes

    model = member_bytes(1000, 7, 7, False)
    rows = []
    ctx = multiprocessing.get_context("spawn")
    for n in (16, 64, 256):
        with cf.ProcessPoolExecutor(1, mp_context=ctx) as pool:
            warm, peak = pool.submit(_measure, n).result()
        rows.append((n, warm, peak, (peak - warm) / n))
    stamp = datetime.datetime.now().strftime("%Y-%m-%dT%H%M")
    print(f"# Study chunk memory, {stamp}\n")
    print(f"{platform.processor() or platform.machine()}, Python "
          f"{platform.python_version()}\n")
    print(f"Model (member_bytes, Panda 1 s at 1 ms): {model / 1e6:.3f} MB "
          "per member\n")
    print("| members | warm worker [MB] | peak [MB] | added per member "
          "[MB] | measured / model |")
    print("|---|---|---|---|---|")
    for n, warm, peak, per in rows:
        print(f"| {n} | {warm / 1e6:.0f} | {peak / 1e6:.0f} | "
              f"{per / 1e6:.3f} | {per / model:.2f} |")


if __name__ == "__main__":
    main()
