r"""FIDC's steady error under encoder quantization.

**The bound.** With the model exact and the reference held at q_d, each
joint's error obeys (Eq. (9) of [SuZheng2011], the law fed the measured
error) :math:`\ddot e = -K_p \mathrm{Sig}(e_m)^{a_1} - K_d
\mathrm{Sig}(\dot e)^{a_2}`, where the encoder of step s rounds the
position, :math:`q_m = s\,\mathrm{round}(q / s)`, so that
:math:`e_m = q_m - q_d` is constant on each cell
:math:`[(j - \tfrac12) s, (j + \tfrac12) s)` of q and
:math:`|e_m - e| \le s/2`. (The velocity is measured exactly.)

1. No state is at rest unless q_d lies on the grid: at rest
   :math:`\ddot e = 0` needs :math:`e_m = 0`.
2. Write :math:`q_d = j_0 s + f s` with :math:`0 < f < 1/2`. In the
   cell of q_d, :math:`e_m = -f s < 0` pushes q up; in the next cell up,
   :math:`e_m = (1 - f) s > 0` pushes it down. Both push q towards the
   boundary :math:`b = (j_0 + \tfrac12) s` between them, the damping
   term removes the velocity, and q ends at b: the steady error is
   :math:`e_\infty = b - q_d = (\tfrac12 - f)\,s`, so
   :math:`|e_\infty| \le s / 2` whatever q_d (f and 1 - f are the same
   case mirrored).
3. The loop is sampled: the torque is held over T, so q does not stop
   on b but chatters across it. Near b the commanded acceleration is at
   most :math:`U = K_p ((1 - f) s)^{a_1}` plus the damping term, and one
   period overshoots b by about :math:`U T^2`; the chatter is a few
   periods of that. We allow :math:`m = 20\,K_p s^{a_1} T^2` (about
   23 U T^2): over twice the chatter measured (2026-12-16: 5 to 9 U T^2
   on this arm), and still under 6 % of s at the finest step below, so a
   wrong step, a wrong grid or another fixed point (f s instead of
   (1/2 - f) s) fails.

Checked on the library's own loop (``simulate`` with
:class:`~finite_time_ctrl.sensors.Quantization`), on both
joints of the paper's arm, for steps s spanning more than a decade.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.sensors import Quantization
from finite_time_ctrl.trajectories import Sinusoid

DT = 1e-3  # [s]
KP, KD, A1 = 50.0, 25.0, 0.5
T_FINAL = 3.0  # [s]: settles in ~0.5 s from 0.05 rad; the last 1 s is kept
COUNTS = (2**10, 2**12, 2**14)  # s = 6.1e-3 ... 3.8e-4 rad


def _steady_errors(robot, counts, f):
    """Return (s, the errors of the last second, shape (1000, 2))."""
    s = 2.0 * math.pi / counts
    # q_d at a fraction f of a step above a grid point, on both joints.
    q_d = np.array([round(0.4 / s), round(-0.6 / s)]) * s + f * s
    hold = Sinusoid(robot, 0.0, 1.0, center=q_d)  # amplitude 0: held
    law = ftc.FIDC(robot, Kp=KP, Kd=KD, a1=A1)
    r = ftc.simulate(
        robot,
        law,
        hold,
        q_d + 0.05,
        t_final=T_FINAL,
        dt=DT,
        sensor=Quantization(robot, counts),
    )
    return s, r.e[-round(1.0 / DT) :]


@pytest.mark.parametrize("f", [0.25, 0.1])
@pytest.mark.parametrize("counts", COUNTS)
def test_steady_error_is_the_predicted_multiple_of_the_step(
    paper_arm, counts, f
):
    s, e = _steady_errors(paper_arm, counts, f)
    margin = 20.0 * KP * s**A1 * DT**2  # [rad], point 3 of the docstring
    assert margin < 0.06 * s
    predicted = (0.5 - f) * s  # point 2
    np.testing.assert_allclose(e, predicted, rtol=0, atol=margin)
    # The bound whatever q_d: |e| <= s / 2 (+ the sampled chatter).
    assert np.abs(e).max() <= 0.5 * s + margin


def test_the_steady_error_scales_with_the_step(paper_arm):
    """Over a factor 16 in s the steady error grows as s^1 (a fit)."""
    steps, errors = [], []
    for counts in COUNTS:
        s, e = _steady_errors(paper_arm, counts, 0.25)
        steps.append(s)
        errors.append(np.abs(e).mean())
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    # Chatter of ~U T^2 ~ s^a1 on an error ~ s: at most 4 % of the
    # error at the finest step, so the slope is 1 within 0.03.
    assert slope == pytest.approx(1.0, abs=0.03)
