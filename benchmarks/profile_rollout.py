"""Line-level profile of one rollout (cProfile cannot see inside Pinocchio).

Usage::

    pip install line_profiler
    python benchmarks/profile_rollout.py [paper_2dof|panda] [--seconds 1]

Prints, per line of the loop, the RK4 step, the plant's forward dynamics
and the controller, the time spent there: a line that is one Pinocchio call
shows that call's cost, the rest is Python and NumPy overhead.

"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _models  # noqa: E402
from line_profiler import LineProfiler  # noqa: E402

import finite_time_ctrl as ftc  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robot", nargs="?", default="paper_2dof")
    parser.add_argument("--seconds", type=float, default=1.0)
    args = parser.parse_args(argv)
    from finite_time_ctrl import _loop, robot
    from finite_time_ctrl.controllers.base import InverseDynamicsController
    from finite_time_ctrl.integrators import RK4
    from finite_time_ctrl.plants import PinocchioPlant

    case = _models.load(args.robot)
    ctrl = ftc.FIDC(case.robot, Kp=50.0, Kd=25.0, a1=0.5)
    prof = LineProfiler()
    targets = [
        _loop.run_loop,
        PinocchioPlant.step,
        RK4.step,
        robot.Robot._forward_dynamics,
        robot.Robot._inverse_dynamics,
        robot._solve_spd,
        InverseDynamicsController.torques,
        type(ctrl).acceleration,
        ftc.sig,
    ]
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
