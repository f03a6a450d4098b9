"""Line-level profile of one rollout (cProfile cannot see inside Pinocchio).

Usage::

    pip install line_profiler
    python benchmarks/profile_rollout.py [paper_2dof|panda] [--seconds 1]

Prints, per line of the loop, the RK4 step, the plant's forward dynamics
and the controller, the time spent there: a line that is one Pinocchio call
shows that call's cost, the rest is Python and NumPy overhead.

With the compiled kernels (finite_time_ctrl._kernels) the loop and RK4 run
in C (``simulate._compiled_loop`` is one line, ``run_loop``) and only the
controller's lines are resolved; ``FTC_KERNELS=0 python
benchmarks/profile_rollout.py ...`` profiles the NumPy path line by line.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import importlib  # noqa: E402

import _models  # noqa: E402
from line_profiler import LineProfiler  # noqa: E402

import finite_time_ctrl as ftc  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robot", nargs="?", default="paper_2dof")
    parser.add_argument("--seconds", type=float, default=1.0)
    args = parser.parse_args(argv)
    # The package re-exports a function under the module's name.
    sim_mod = importlib.import_module("finite_time_ctrl.simulate")
    robot_mod = importlib.import_module("finite_time_ctrl.robot")
    case = _models.load(args.robot)
    ctrl = ftc.FIDC(case.robot, Kp=50.0, Kd=25.0, a1=0.5)
    prof = LineProfiler()
    targets = [
        sim_mod._loop,
        sim_mod._compiled_loop,
        robot_mod.Robot._forward,
        type(ctrl).compute_torque,
        ftc.sig,
    ]
    for name in dir(sim_mod):
        if name.startswith("_rk4") or name.startswith("_make_forward"):
            targets.append(getattr(sim_mod, name))
    for name in ("_forward_function", "_solve_spd"):
        if hasattr(robot_mod.Robot, name):
            targets.append(getattr(robot_mod.Robot, name))
        if hasattr(robot_mod, name):
            targets.append(getattr(robot_mod, name))
    for f in targets:
        prof.add_function(f)
    prof.enable_by_count()
    ftc.simulate(
        case.robot,
        ctrl,
        case.trajectory,
        case.q0,
        t_final=args.seconds,
        dt=1e-3,
    )
    prof.disable_by_count()
    prof.print_stats(output_unit=1e-6, stripzeros=True)


if __name__ == "__main__":
    main()
