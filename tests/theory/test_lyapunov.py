"""The Lyapunov function of Eq. (11) and its derivative, Eq. (12)-(13)."""

from __future__ import annotations

import numpy as np

from finite_time_ctrl import sig, simulate
from finite_time_ctrl.paper import Q0, paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory
from tests.theory.closed_loop import error_acceleration


def lyapunov(ctrl, e, de):
    """Eq. (11): V = de.de / 2 + sum kp_i |e_i|^(a1+1) / (a1 + 1)."""
    a1 = ctrl.a1
    return 0.5 * np.sum(de**2, axis=-1) + np.sum(
        ctrl.Kp * np.abs(e) ** (a1 + 1), axis=-1
    ) / (a1 + 1)


def test_vdot_matches_eq13_on_the_closed_loop(paper_arm, rng):
    """Eq. (12) along the library's closed loop equals Eq. (13)."""
    ctrl = paper_controllers(paper_arm)["FIDC"]
    for _ in range(100):
        e = rng.uniform(-2, 2, 2)
        de = rng.uniform(-3, 3, 2)
        dde = error_acceleration(ctrl, paper_arm, e, de)
        vdot_12 = de @ dde + de @ (ctrl.Kp * sig(e, ctrl.a1))
        vdot_13 = -de @ (ctrl.Kd * sig(de, ctrl.a2))
        # dde is a difference of O(1e2) accelerations: round-off 1e-12.
        np.testing.assert_allclose(vdot_12, vdot_13, rtol=0, atol=1e-10)
        assert vdot_13 <= 0.0


def _largest_increase(dt):
    arm_ctrl = paper_controllers()["FIDC"]
    ro = simulate(
        arm_ctrl.robot, arm_ctrl, PaperTrajectory(), Q0, t_final=2.0, dt=dt
    )
    V = lyapunov(arm_ctrl, ro.e, ro.de)
    return float(np.max(np.diff(V))), V


def test_v_is_non_increasing_in_the_continuous_time_limit():
    """Under sampling V may rise by the ZOH's perturbation, which must
    vanish as dt -> 0.

    Holding the torque over a period perturbs e'' by O(dt), so a step can
    raise V by at most O(dt^2) (|de| |delta| dt). Each halving of dt must
    therefore shrink the largest rise by at least 4x; it must never exceed
    a tiny fraction of V(0).
    """
    rises = []
    for dt in (1e-3, 5e-4, 2.5e-4):
        rise, V = _largest_increase(dt)
        rises.append(max(rise, 0.0))
        assert rise < 1e-8 * V[0]
        assert V[-1] < 1e-8 * V[0]  # and V does fall, by 8 decades
    assert rises[1] <= rises[0] / 4 and rises[2] <= rises[1] / 4, rises
