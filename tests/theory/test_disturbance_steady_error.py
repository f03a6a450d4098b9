"""Steady error under a constant disturbance.

With the model exact and the reference held at q_d, a constant torque d
gives the plant the acceleration delta = M(q)^-1 d beyond the law's. At
rest (e' = 0, e'' = 0) the commanded acceleration cancels it:
Kp sig(e)^a1 = delta for FIDC, Kp e = delta for IDC. So
|e| = (|delta| / Kp)^(1 / a1) against |delta| / Kp, and integral action
(PID) removes it. At rest the held torque is constant, so the sampled
loop has the same fixed point as the continuous one: what the fit sees is
the fixed point, up to how far the 4 s rollout has converged.
"""

from __future__ import annotations

import numpy as np

import finite_time_ctrl as ftc
from finite_time_ctrl.disturbances import TorqueDisturbance
from finite_time_ctrl.trajectories import Sinusoid
from tests import closed_form as cf

DT = 1e-3  # [s]
KP, KD, A1 = 100.0, 20.0, 0.5
Q_D = np.array([0.4, -0.6])  # [rad], held
DISTURBANCES = np.geomspace(0.5, 5.0, 4)  # [N m] on joint 2, one decade


def _steady_error(robot, ctrl, d2):
    d = TorqueDisturbance(robot, "constant", [0.0, d2])
    hold = Sinusoid(robot, 0.0, 1.0, center=Q_D)
    r = ftc.simulate(robot, ctrl, hold, Q_D, t_final=4.0, dt=DT, disturbance=d)
    q = r.q[-1]
    # The acceleration the disturbance adds, from the closed form Eq. (15).
    delta = np.linalg.solve(cf.mass_matrix(q), np.array([0.0, d2]))
    return np.abs(r.e[-1]), np.abs(delta)


def _slopes(ctrl, robot):
    e, delta = zip(*(_steady_error(robot, ctrl, d) for d in DISTURBANCES))
    e, delta = np.array(e), np.array(delta)
    return (
        [
            np.polyfit(np.log(delta[:, j]), np.log(e[:, j]), 1)[0]
            for j in (0, 1)
        ],
        e,
        delta,
    )


def test_fidc_steady_error_is_delta_over_kp_to_the_one_over_a1(paper_arm):
    fidc = ftc.FIDC(paper_arm, Kp=KP, Kd=KD, a1=A1)
    slopes, e, delta = _slopes(fidc, paper_arm)
    # The fixed point is exact, but FIDC creeps into it: the velocity
    # term's gain Kd |de|^(a2 - 1) grows without bound as de -> 0, an
    # overdamped last approach (|v| ~ 7e-6 rad/s at 4 s for the largest
    # delta, 1.4e-3 relative still to go; 8 s leaves 5e-4). 5e-3 allows
    # that residual; a wrong exponent would miss by a factor ~2 per decade.
    np.testing.assert_allclose(slopes, 1 / A1, rtol=5e-3)
    np.testing.assert_allclose(e, (delta / KP) ** (1 / A1), rtol=5e-3)


def test_idc_steady_error_is_delta_over_kp_and_larger_for_small_delta(
    paper_arm,
):
    idc = ftc.IDC(paper_arm, Kp=KP, Kd=KD)
    slopes, e, delta = _slopes(idc, paper_arm)
    np.testing.assert_allclose(slopes, 1.0, rtol=1e-3)
    np.testing.assert_allclose(e, delta / KP, rtol=1e-3)
    # For delta < Kp the power 1/a1 = 2 makes FIDC's error the smaller.
    assert np.all(delta < KP)
    assert np.all((delta / KP) ** (1 / A1) < e)


def test_pid_integral_action_removes_the_steady_error(paper_arm):
    pid = ftc.PID(paper_arm, Kp=KP, Ki=200.0, Kd=KD)
    e, delta = _steady_error(paper_arm, pid, DISTURBANCES[-1])
    idc_error = delta / KP
    # The integral converges exponentially (slowest pole ~0.3 s here):
    # after 4 s what remains is below 1e-3 of IDC's offset.
    assert np.all(e < 1e-3 * idc_error.max())
