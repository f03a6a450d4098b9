"""Target 2: a 5 s, 1 ms, RK4 rollout against the Pinocchio calls it makes.

A step of ``simulate`` calls the controller (one RNEA for FIDC) and the
plant's forward dynamics four times (RK4): four ABA (world convention, as
the loop does) for a plain model, four CRBA + nonlinear-effects pairs for a
model with mimic joints, which ABA refuses. ``PinocchioFloor`` times
exactly those calls, bare, in a Python loop: the cost no Python loop
around Pinocchio can beat.
"""

from __future__ import annotations

import _models
import numpy as np
import pinocchio as pin

import finite_time_ctrl as ftc

T_FINAL = 5.0  # [s]
DT = 1e-3  # [s]
N_STEPS = round(T_FINAL / DT)


class Rollout:
    """``simulate`` of FIDC, one RK4 sub-step per control period."""

    params = (list(_models.NAMES),)
    param_names = ("robot",)
    #: Divide a timing by this to get the cost per control step.
    per = N_STEPS

    def setup(self, robot):
        self.case = _models.load(robot)
        self.ctrl = _models.paper_gains(self.case.robot)["FIDC"]

    def time_simulate(self, robot):
        c = self.case
        ftc.simulate(
            c.robot, self.ctrl, c.trajectory, c.q0, t_final=T_FINAL, dt=DT
        )


class PinocchioFloor:
    """The Pinocchio calls of one rollout step, bare: 4 fd + 1 rnea."""

    params = (list(_models.NAMES),)
    param_names = ("robot",)
    per = N_STEPS

    def setup(self, robot):
        case = _models.load(robot)
        m = case.robot.model
        self.m, self.d = m, m.createData()
        self.q, self.v = case.q0, np.full(m.nv, 0.3)
        self.tau = np.full(m.nv, 0.1)
        self.mimic = case.robot.has_mimic

    def time_floor(self, robot):
        m, d, q, v, tau = self.m, self.d, self.q, self.v, self.tau
        aba, rnea, crba = pin.aba, pin.rnea, pin.crba
        nle, world = pin.nonLinearEffects, pin.Convention.WORLD
        if self.mimic:
            for _ in range(N_STEPS):
                rnea(m, d, q, v, tau)
                crba(m, d, q)
                nle(m, d, q, v)
                crba(m, d, q)
                nle(m, d, q, v)
                crba(m, d, q)
                nle(m, d, q, v)
                crba(m, d, q)
                nle(m, d, q, v)
        else:
            for _ in range(N_STEPS):
                rnea(m, d, q, v, tau)
                aba(m, d, q, v, tau, world)
                aba(m, d, q, v, tau, world)
                aba(m, d, q, v, tau, world)
                aba(m, d, q, v, tau, world)
