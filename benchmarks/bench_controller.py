"""Target 1: one controller torque step against one bare ``pin.rnea``.

asv-style: each ``time_*`` method is one timed operation; ``params`` lists
the cases. ``run.py`` times them (asv itself is not needed).
"""

from __future__ import annotations

import _models
import numpy as np
import pinocchio as pin

LAWS = ("FIDC", "IDC", "CTSM", "CFPD+")


class ControllerStep:
    """The torque of one law at one state, as the rollout loop calls it."""

    params = (list(_models.NAMES), list(LAWS))
    param_names = ("robot", "law")

    def setup(self, robot, law):
        case = _models.load(robot)
        self.ctrl = _models.paper_gains(case.robot)[law]
        ref = case.trajectory(1.234)
        self.args = (case.q0, np.full(case.robot.nv, 0.3), ref.q, ref.v, ref.a)

    def time_compute_torque(self, robot, law):
        """The unchecked hot path (what simulate calls)."""
        self.ctrl.compute_torque(*self.args)

    def time_torque_checked(self, robot, law):
        """The public method: shape checks, then compute_torque."""
        self.ctrl.torque(*self.args)


class BareRnea:
    """The yardstick: one ``pin.rnea`` call from Python."""

    params = (list(_models.NAMES),)
    param_names = ("robot",)

    def setup(self, robot):
        case = _models.load(robot)
        m = case.robot.model
        self.args = (
            m,
            m.createData(),
            case.q0,
            np.full(m.nv, 0.3),
            np.full(m.nv, 0.1),
        )

    def time_rnea(self, robot):
        pin.rnea(*self.args)
