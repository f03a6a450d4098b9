"""Write the paper's FIDC rollout as an HTML replay, then serve it live."""

# /// script
# requires-python = ">=3.10"
# dependencies = ["finite_time_ctrl"]
# ///

import os

import finite_time_ctrl as ftc
from finite_time_ctrl import viewer
from finite_time_ctrl.paper import paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory

arm = ftc.load_robot("paper_2dof")
fidc = paper_controllers(arm)["FIDC"]
rollout = ftc.simulate(
    arm, fidc, PaperTrajectory(), [2.0, -1.0], t_final=5.0, dt=1e-3
)
page = viewer.export_html(arm, rollout, "paper_2dof_fidc.html")
print(f"wrote {page}: open it in a browser")
if not os.environ.get("FTC_HEADLESS"):
    viewer.serve(arm, rollout)  # prints the URL; Ctrl-C to stop
