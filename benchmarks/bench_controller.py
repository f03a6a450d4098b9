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
    """The torque of one law at one state, as the rollout loop calls it
    (``torques`` on rows of shape (1, n))."""

    params = (list(_models.NAMES), list(LAWS))
    param_names = ("robot", "law")

    def setup(self, robot, law):
        case = _models.load(robot)
        self.ctrl = _models.paper_gains(case.robot)[law]
        ref = case.trajectory(1.234)
        self.args = (case.q0, np.full(case.robot.nv, 0.3), ref.q, ref.v, ref.a)
        self.rows = tuple(x[None] for x in self.args)

    def time_torques(self, robot, law):
        """The unchecked batch law on one row (what simulate calls)."""
        self.ctrl.batch_torques(*self.rows)

    def time_torque_checked(self, robot, law):
        """The public single-state method: shape checks, then torques."""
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


class BatchedControllerStep:
    """The torque of one law for N members at once, as simulate_batch
    computes it (the law on (N, n) arrays and one ``rneaInParallel`` on
    one thread), per member."""

    params = (list(_models.NAMES), ["FIDC"], [256])
    param_names = ("robot", "law", "n_members")

    def setup(self, robot, law, n_members):
        case = _models.load(robot)
        ctrl = _models.paper_gains(case.robot)[law]
        n = case.robot.nv
        rng = np.random.default_rng(3)
        self.torque = ctrl.torques
        ref = case.trajectory(1.234)
        self.args = (
            case.q0 + 0.1 * rng.standard_normal((n_members, n)),
            0.3 * rng.standard_normal((n_members, n)),
            np.tile(ref.q, (n_members, 1)),
            np.tile(ref.v, (n_members, 1)),
            np.tile(ref.a, (n_members, 1)),
        )
        self.per = n_members

    def time_batched_torque(self, robot, law, n_members):
        self.torque(*self.args)
