"""FIDC with a 20 % heavier link 2 in the plant than in the controller."""

# /// script
# requires-python = ">=3.10"
# dependencies = ["finite_time_ctrl"]
# ///

import numpy as np
import pinocchio as pin

import finite_time_ctrl as ftc
from finite_time_ctrl.paper import GAINS, Q0
from finite_time_ctrl.trajectories import PaperTrajectory

nominal = ftc.load_robot("paper_2dof")
model = pin.Model(nominal.model)
link2 = model.getJointId("joint2")
inertia = model.inertias[link2]
model.inertias[link2] = pin.Inertia(
    1.2 * inertia.mass, inertia.lever, 1.2 * inertia.inertia
)
plant = ftc.Robot(model, name="paper_2dof (heavier link 2)")

for name, cls in (("fidc", ftc.FIDC), ("idc", ftc.IDC)):
    ctrl = cls(nominal, **GAINS[name])
    ro = ftc.simulate(plant, ctrl, PaperTrajectory(), Q0, t_final=5.0, dt=1e-3)
    late = ro.t >= 4.0
    print(
        f"{cls.label}: max |e| over the last second [rad]:",
        np.abs(ro.e[late]).max(axis=0),
    )
