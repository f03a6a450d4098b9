"""Sweep FIDC's time scale c, (c^2 Kp, c^(2-a2) Kd), in one batched run."""

# /// script
# requires-python = ">=3.10"
# dependencies = ["finite_time_ctrl"]
# ///

import numpy as np

import finite_time_ctrl as ftc
from finite_time_ctrl.paper import GAINS, Q0
from finite_time_ctrl.trajectories import PaperTrajectory

arm = ftc.load_robot("paper_2dof")
a1 = GAINS["fidc"]["a1"]
a2 = 2 * a1 / (1 + a1)
scales = np.linspace(0.75, 2.0, 6)
controllers = [
    ftc.FIDC(
        arm,
        Kp=c**2 * np.array(GAINS["fidc"]["Kp"]),
        Kd=c ** (2 - a2) * np.array(GAINS["fidc"]["Kd"]),
        a1=a1,
    )
    for c in scales
]
q0 = np.tile(Q0, (len(scales), 1))
rollouts = ftc.simulate_batch(
    arm, controllers, PaperTrajectory(), q0, t_final=4.0, dt=1e-3
)
for c, ro in zip(scales, rollouts):
    settle = ftc.metrics.settling_time(ro, 1e-3)
    peak, _ = ftc.metrics.peak_abs_torque(ro)
    print(f"c={c:.2f}: settling {settle} s, peak |tau| {peak.round(1)} N m")
