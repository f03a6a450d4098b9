"""Target 3: N Panda rollouts in lockstep against one after another.

Both run FIDC with one RK4 sub-step per 1 ms period; the members start
from different initial states. Throughput is robot-steps per second. The
horizon is 1 s (1000 steps per member) to keep the sequential baseline
short on a shared machine; the cost per step does not depend on it.
"""

from __future__ import annotations

import _models
import numpy as np

import finite_time_ctrl as ftc

T_FINAL = 1.0  # [s]
DT = 1e-3  # [s]
N_STEPS = round(T_FINAL / DT)
#: Members of the sequential baseline (its cost is linear in N).
N_SEQUENTIAL = 16


def _initial_states(case, n):
    rng = np.random.default_rng(5)
    return case.q0 + 0.2 * rng.standard_normal((n, case.robot.nq))


class Batch:
    """``simulate_batch`` of N members on ``n_threads`` threads."""

    params = ([256], [1, 2])
    param_names = ("n_members", "n_threads")

    def setup(self, n_members, n_threads):
        self.case = _models.load("panda")
        self.ctrl = _models.paper_gains(self.case.robot)["FIDC"]
        self.q0 = _initial_states(self.case, n_members)
        self.per = n_members * N_STEPS  # robot-steps per call

    def time_simulate_batch(self, n_members, n_threads):
        c = self.case
        ftc.simulate_batch(
            c.robot,
            self.ctrl,
            c.trajectory,
            self.q0,
            t_final=T_FINAL,
            dt=DT,
            n_threads=n_threads,
        )


class Sequential:
    """``simulate`` called once per member, one after another."""

    params = ([N_SEQUENTIAL],)
    param_names = ("n_members",)

    def setup(self, n_members):
        self.case = _models.load("panda")
        self.ctrl = _models.paper_gains(self.case.robot)["FIDC"]
        self.q0 = _initial_states(self.case, n_members)
        self.per = n_members * N_STEPS

    def time_simulate_loop(self, n_members):
        c = self.case
        for q0 in self.q0:
            ftc.simulate(
                c.robot, self.ctrl, c.trajectory, q0, t_final=T_FINAL, dt=DT
            )


class BatchFloor:
    """The Pinocchio calls of one lockstep step, bare: 1 rneaInParallel
    and 4 abaInParallel over the N members."""

    params = ([256], [1, 2])
    param_names = ("n_members", "n_threads")

    def setup(self, n_members, n_threads):
        import pinocchio as pin

        case = _models.load("panda")
        m = case.robot.model
        self.pin, self.n_threads = pin, n_threads
        self.pool = pin.ModelPool(m, n_threads)
        q0 = _initial_states(case, n_members)
        self.Q = q0.T.copy(order="F")
        self.V = np.full((m.nv, n_members), 0.3, order="F")
        self.T = np.full((m.nv, n_members), 0.1, order="F")
        self.out = np.empty((m.nv, n_members), order="F")
        self.per = n_members * N_STEPS

    def time_batch_floor(self, n_members, n_threads):
        pin, nt, pool = self.pin, self.n_threads, self.pool
        Q, V, T, out = self.Q, self.V, self.T, self.out
        rnea, aba = pin.rneaInParallel, pin.abaInParallel
        for _ in range(N_STEPS):
            rnea(nt, pool, Q, V, T, out)
            aba(nt, pool, Q, V, T, out)
            aba(nt, pool, Q, V, T, out)
            aba(nt, pool, Q, V, T, out)
            aba(nt, pool, Q, V, T, out)
