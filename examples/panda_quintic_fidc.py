"""Move a Panda (fingers locked) rest to rest with FIDC; print the errors."""

# /// script
# requires-python = ">=3.10"
# dependencies = ["finite_time_ctrl"]
# ///

import numpy as np

import finite_time_ctrl as ftc

panda = ftc.load_robot("panda", locked_joints=["panda_finger_joint1"])
# Mid-range, not the neutral q = 0, which is outside joint 4's limits.
q_start = 0.5 * (panda.lower_position_limit + panda.upper_position_limit)
q_goal = q_start + np.array([0.5, -0.3, 0.4, -0.6, 0.3, 0.5, -0.4])  # [rad]
move = ftc.trajectories.Quintic(panda, q_start, q_goal, duration=2.0)
ftc.check_limits(panda, move)  # raises if the motion leaves the limits

fidc = ftc.FIDC(panda, Kp=50.0, Kd=25.0, a1=0.5)
rollout = ftc.simulate(panda, fidc, move, q_start + 0.05, t_final=3.0, dt=1e-3)
print("settling to 1e-4 rad [s]:", ftc.metrics.settling_time(rollout, 1e-4))
print("final |e| [rad]:", np.abs(rollout.e[-1]).max())
