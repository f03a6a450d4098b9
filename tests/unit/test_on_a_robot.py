"""The loop of docs/on_a_robot.md runs as printed and does what it says.

The page's two ``python`` blocks (what to build once, the loop) are
executed as they stand, with ``hardware`` a simulated robot: a
:class:`PinocchioPlant` stepped by hand, one control period per
``wait()``. The loop must reproduce ``simulate(..., saturate=True)`` on
the same plant, which makes the calls in the same order (read at t_k,
reference at t_k, torque, clip, hold over the period, state from the
samples at t_k). Measured 2026-12-16 on mutated copies of the loop: the
reference taken one period ahead leaves simulate by 6e-5 rad, and PID
with its update_state result dropped by 1.2e-2 rad, both far above AGREE.
(The paper arm's 2000 N m limits are never reached here, so the clip is
not what this test checks.)
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.disturbances import TorqueDisturbance
from finite_time_ctrl.plants import PinocchioPlant

PAGE = Path(__file__).resolve().parents[2] / "docs" / "on_a_robot.md"
BLOCK = re.compile(r"```python\n(.*?)```", re.S)
# Both loops evaluate the same law on the same states, but simulate
# samples the reference in chunks and the law on (1, n) rows where the
# page calls traj(t) and torque(): at most round-off, which the closed
# loop would carry for 500 periods. Measured on 2026-12-16: bit-identical
# (0.0); the allowance is for other NumPy and Pinocchio builds.
AGREE = 1e-12  # [rad]


class SimulatedHardware:
    """A robot driver stand-in: read encoders, send torques, wait a period.

    Args:
        plant: The simulated robot, a Plant.
        q0: Initial configuration, shape (nq,).
        dt: The control period [s].
    """

    def __init__(self, plant, q0, dt):
        self.plant, self.dt = plant, dt
        self.q, self.v = q0[None].copy(), np.zeros((1, plant.nv))
        self.tau = None
        self.reads = []

    def read(self):
        """Return (q, v) at this instant, shapes (nq,), (nv,)."""
        self.reads.append(self.q[0].copy())
        return self.q[0].copy(), self.v[0].copy()

    def send(self, tau):
        """Hold ``tau`` (nv,) [N m] over the coming period."""
        self.tau = np.array(tau, dtype=float)[None]

    def wait(self):
        """Let one control period pass under the held torque."""
        self.q, self.v = self.plant.step(self.q, self.v, self.tau, self.dt)


class _Disturbed:
    """The hardware's arm: a plant feeling a constant torque d [N m]."""

    def __init__(self, plant, d):
        self.plant, self.d = plant, np.asarray(d, dtype=float)
        self.nq, self.nv = plant.nq, plant.nv

    def step(self, q, v, tau, dt):
        return self.plant.step(q, v, tau + self.d, dt)


def _blocks():
    build, loop = BLOCK.findall(PAGE.read_text())[:2]
    return build, loop


@pytest.mark.parametrize("law", ["page", "pid"])
def test_the_pages_loop_tracks_like_simulate(law):
    build, loop = _blocks()
    ns: dict = {}
    exec(compile(build, f"{PAGE.name}: build block", "exec"), ns)
    robot, traj, dt = ns["robot"], ns["traj"], ns["dt"]
    disturbance = [0.0, 0.0]  # [N m]
    if law == "pid":
        # A stateful law under a constant torque it does not know: its
        # integral, threaded as the page says, moves the torque by
        # Ki * integral of e (about 1 rad/s^2 here within 0.5 s), far
        # above AGREE, so a dropped or misplaced update_state shows.
        ns["ctrl"] = ftc.PID(robot, Kp=50.0, Ki=100.0, Kd=25.0)
        ns["state"] = ns["ctrl"].init_state(1)
        disturbance = [0.0, 1.5]
    ctrl = ns["ctrl"]
    plant = _Disturbed(PinocchioPlant(robot), disturbance)
    q0 = traj(0.0).q + np.array([0.05, -0.05])  # 0.05 rad off [rad]
    hardware = SimulatedHardware(plant, q0, dt)
    ns["hardware"] = hardware
    exec(compile(loop, f"{PAGE.name}: loop block", "exec"), ns)

    n_steps = ns["n_steps"]
    t_final = n_steps * dt
    ro = ftc.simulate(
        robot,
        ctrl,
        traj,
        q0,
        t_final=t_final,
        dt=dt,
        saturate=True,
        disturbance=TorqueDisturbance(robot, "constant", disturbance),
    )
    assert len(hardware.reads) == n_steps == len(ro.t) - 1
    np.testing.assert_allclose(
        np.array(hardware.reads), ro.q[:-1], rtol=0, atol=AGREE
    )
    np.testing.assert_allclose(hardware.q[0], ro.q[-1], rtol=0, atol=AGREE)
    if law == "page":
        # And the page's FIDC tracks: 0.05 rad off at t = 0, it is at
        # 8.7e-6 rad after 0.5 s (measured 2026-12-16; finite-time
        # convergence, still settling). IDC with the same gains is at
        # 1.9e-2 rad then (its slow pole is 2.2 1/s), so the bound 1e-4
        # also tells FIDC from a linear law.
        e = np.abs(hardware.q[0] - traj(t_final).q)
        assert e.max() < 1e-4, e


def test_the_pages_control_loop_block_is_simulate():
    """The page's third block, ControlLoop in the same loop, is simulate.

    It runs after the build block, with the same simulated hardware; on
    the same plant, ``simulate(..., saturate=True)`` of the same law must
    give the same states (bit for bit on NumPy, and on the engine, where
    the law's twin runs, within AGREE).
    """
    blocks = BLOCK.findall(PAGE.read_text())
    build, third = blocks[0], blocks[2]
    assert "ControlLoop" in third
    ns: dict = {}
    exec(compile(build, f"{PAGE.name}: build block", "exec"), ns)
    robot, traj, dt = ns["robot"], ns["traj"], ns["dt"]
    q0 = traj(0.0).q + np.array([0.05, -0.05])  # 0.05 rad off [rad]
    ns["hardware"] = hardware = SimulatedHardware(
        PinocchioPlant(robot), q0, dt
    )
    exec(compile(third, f"{PAGE.name}: ControlLoop block", "exec"), ns)
    ro = ftc.simulate(
        robot,
        ns["ctrl"],
        traj,
        q0,
        t_final=ns["n_steps"] * dt,
        dt=dt,
        saturate=True,
    )
    np.testing.assert_allclose(
        np.array(hardware.reads), ro.q[:-1], rtol=0, atol=AGREE
    )
    np.testing.assert_allclose(hardware.q[0], ro.q[-1], rtol=0, atol=AGREE)
