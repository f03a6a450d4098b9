"""Finite-time settling of FIDC, Theorem 1, against IDC's exponential decay.

Under sampling with zero-order hold a finite-time controller converges to a
neighbourhood of zero whose size is a power of the sampling period set by
the homogeneity weights (Levant 2005): for a dilation of degree k < 0 and
weights r_i, |x_i| = O(tau^(r_i / -k)). For FIDC with a1 = 1/2, k = -1/2,
r = (2, 3/2): |e| = O(tau^4), |de| = O(tau^3). A linear controller has no
such floor: its error keeps decaying as exp(-lambda t).
"""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.paper import Q0, paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory
from tests.theory.closed_loop import Constant

SET_POINT = (0.3, 0.2)
PERIODS = (4e-3, 2e-3, 1e-3, 5e-4)  # [s]


def _floor(ctrl, dt, trajectory, t_final=6.0, window=1.0):
    ro = ftc.simulate(ctrl.robot, ctrl, trajectory, Q0, t_final=t_final, dt=dt)
    last = ro.t >= t_final - window
    return np.abs(ro.e[last]).max(axis=0), np.abs(ro.de[last]).max(axis=0)


def _slopes(values):
    """Log-log slope of values against PERIODS, per joint."""
    x = np.log(PERIODS)
    return np.polyfit(x, np.log(np.asarray(values)), 1)[0]


@pytest.fixture(scope="module")
def regulation():
    ctrls = paper_controllers()
    out = {}
    for name in ("FIDC", "IDC"):
        floors = [
            _floor(ctrls[name], dt, Constant(SET_POINT)) for dt in PERIODS
        ]
        out[name] = (
            np.array([f[0] for f in floors]),
            np.array([f[1] for f in floors]),
        )
    return out


def test_fidc_floor_scales_with_the_homogeneity_weights(regulation):
    ctrl = paper_controllers()["FIDC"]
    k = ctrl.homogeneity_degree
    r1, r2 = ctrl.homogeneity_weights
    e, de = regulation["FIDC"]
    # Fitted over a factor 8 of tau; pre-asymptotic terms and the plant's
    # own motion within a period move the slope by far less than 0.3.
    np.testing.assert_allclose(_slopes(e), r1 / -k, atol=0.3)
    np.testing.assert_allclose(_slopes(de), r2 / -k, atol=0.3)
    # At the paper's 1 ms the floor is below 1e-8 rad: reached, not
    # approached.
    assert np.all(e[2] < 1e-8)


def test_idc_is_still_decaying_exponentially(regulation):
    e, _ = regulation["IDC"]
    # No sampling floor: the error after 5 s does not depend on tau (less
    # than 5% change over a factor 8), it is the tail of the decay ...
    assert np.all(np.abs(e / e[-1] - 1) < 0.05)
    # ... far above FIDC's floor at the same period.
    assert np.all(e[2] > 1e3 * regulation["FIDC"][0][2])


def test_idc_decays_at_the_slow_eigenvalue(paper_arm):
    """e'' + Kd e' + Kp e = 0 decays as exp(-lambda t), lambda the slow
    root (Kd - sqrt(Kd^2 - 4 Kp)) / 2."""
    ctrl = paper_controllers(paper_arm)["IDC"]
    ro = ftc.simulate(
        paper_arm, ctrl, Constant(SET_POINT), Q0, t_final=6.0, dt=1e-3
    )
    lam = (ctrl.Kd - np.sqrt(ctrl.Kd**2 - 4 * ctrl.Kp)) / 2
    late = ro.t >= 3.0
    rate = -np.polyfit(ro.t[late], np.log(np.abs(ro.e[late])), 1)[0]
    # The fast mode is exp(-22 t): gone by t = 3 s to 1e-28 relative; the
    # fit is then exact up to the sampling's O(dt) shift of the root.
    np.testing.assert_allclose(rate, lam, rtol=1e-2)


def test_fidc_tracking_error_is_a_sampling_effect(paper_arm):
    """Tracking Eq. (16), FIDC's late error shrinks with tau; IDC's is
    orders of magnitude larger at the paper's 1 ms.

    The ZOH of a moving reference acts as a perturbation delta = O(tau)
    on e''. A homogeneous system of degree k perturbed by delta keeps
    |e| = O(delta^(r1 / (k + r2))) = O(tau^(1 / a1)) = O(tau^2).
    """
    ctrls = paper_controllers(paper_arm)
    e = np.array(
        [
            _floor(ctrls["FIDC"], dt, PaperTrajectory(), 5.0)[0]
            for dt in PERIODS
        ]
    )
    # Slope 2 from the bound above; the constant differs per joint and the
    # fit over a factor 8 of tau lands within 0.5 of it.
    np.testing.assert_allclose(_slopes(e), 2.0, atol=0.5)
    e_idc, _ = _floor(ctrls["IDC"], 1e-3, PaperTrajectory(), 5.0)
    assert np.all(e_idc > 100 * e[2])


def _settling(ctrl, e0, tol, dt, t_final):
    q0 = np.asarray(SET_POINT) + e0
    ro = ftc.simulate(
        ctrl.robot, ctrl, Constant(SET_POINT), q0, t_final=t_final, dt=dt
    )
    return np.array(ftc.metrics.settling_time(ro, tol), dtype=float)


def test_settling_time_scales_under_dilation(paper_arm):
    """T(eps^r x0) = eps^(-k) T(x0), Lemma 1's homogeneity consequence.

    The flow of a degree-k homogeneous field maps x(t) to
    Delta_eps x(eps^k t). Settling to a tolerance dilated with the
    position weight (eps^r1 tol) therefore takes eps^(-k) times as long;
    sampling is dilated with it (dt -> eps^(-k) dt) so that the sampled
    loop maps too, up to the plant's motion within a period. Times are
    compared to within 3 sampling periods.
    """
    ctrl = paper_controllers(paper_arm)["FIDC"]
    k = ctrl.homogeneity_degree
    r1 = ctrl.homogeneity_weights[0]
    e0, tol, dt = np.array([0.8, -0.5]), 1e-3, 2e-4
    T = _settling(ctrl, e0, tol, dt, 3.0)
    assert np.all(np.isfinite(T))
    eps_values = (0.25, 0.5, 2.0)
    times = []
    for eps in eps_values:
        dt_eps = eps ** (-k) * dt
        T_eps = _settling(
            ctrl,
            eps**r1 * e0,
            eps**r1 * tol,
            dt_eps,
            round(3.0 * eps ** (-k) / dt_eps) * dt_eps,
        )
        np.testing.assert_allclose(T_eps, eps ** (-k) * T, atol=3 * dt_eps)
        times.append(T_eps)
    slope = np.polyfit(np.log(eps_values), np.log(times), 1)[0]
    np.testing.assert_allclose(slope, -k, atol=0.02)


def test_gain_scaling_speeds_up_the_error_dynamics(paper_arm):
    """(c^2 Kp, c^(2-a2) Kd) runs e(t) c times faster: if e(t) solves
    Eq. (9), so does e(c t) with the scaled gains (docs/theory.md)."""
    base = paper_controllers(paper_arm)["FIDC"]
    c = 2.0
    fast = ftc.FIDC(
        paper_arm,
        Kp=c**2 * base.Kp,
        Kd=c ** (2 - base.a2) * base.Kd,
        a1=base.a1,
    )
    e0, tol, dt = np.array([0.8, -0.5]), 1e-3, 2e-4
    T = _settling(base, e0, tol, dt, 3.0)
    T_fast = _settling(fast, e0, tol, dt / c, 1.5)
    np.testing.assert_allclose(T_fast, T / c, atol=3 * dt / c)


def test_fidc_settles_faster_than_every_baseline_on_the_paper_setup():
    """The claim of Section 5: FIDC's transient is the fastest."""
    rollouts = {
        name: ftc.simulate(
            ctrl.robot, ctrl, PaperTrajectory(), Q0, t_final=5.0, dt=1e-3
        )
        for name, ctrl in paper_controllers().items()
    }
    T = {
        name: np.nan_to_num(ftc.metrics.settling_time(ro, 1e-3), nan=np.inf)
        for name, ro in rollouts.items()
    }
    for name in ("IDC", "CTSM", "CFPD+"):
        assert np.all(T["FIDC"] < T[name]), (name, T)
