"""Track Eq. (16) with FIDC on the paper's arm and print the settling times."""

# /// script
# requires-python = ">=3.10"
# dependencies = ["finite_time_ctrl"]
# ///

import numpy as np

import finite_time_ctrl as ftc
from finite_time_ctrl.trajectories import PaperTrajectory

arm = ftc.load_robot("paper_2dof")
ctrl = ftc.FIDC(arm, Kp=[50.0, 40.0], Kd=[25.0, 20.0], a1=0.5)
dt = 1e-3  # [s], the paper's sampling period
rollout = ftc.simulate(
    arm, ctrl, PaperTrajectory(), [2.0, -1.0], t_final=5.0, dt=dt
)
for tol in (1e-2, 1e-3, 1e-4):
    print(f"settling to {tol:g} rad:", ftc.metrics.settling_time(rollout, tol))
print("final |e| [rad]:", np.abs(rollout.e[-1]))
