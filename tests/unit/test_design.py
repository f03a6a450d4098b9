"""finite_time_ctrl.design: settling times, gains, effort budget, floor."""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import design
from finite_time_ctrl.design._scalar import ScalarFIDC
from finite_time_ctrl.paper import GAINS, Q0, paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory, Sinusoid

A1 = 0.5
A2 = 2 * A1 / (1 + A1)
K = A1 - 1  # homogeneity degree
R1, R2 = 2.0, A1 + 1  # weights


# -- settling_time: accuracy and the two identities -----------------------
def test_settling_time_converges_as_the_step_tolerance_tightens():
    law = ScalarFIDC(50.0, 25.0, A1, A2)
    times = [law.flow(2.0, 0.0, rtol=r) for r in (1e-8, 1e-10, 1e-12)]
    # RK4 with step doubling: the error falls with rtol. Measured, 1e-10
    # and 1e-12 agree to 8e-12 (the docs' "about 1e-11"); 1e-9 bounds it
    # with margin for another machine's rounding.
    assert abs(times[1] - times[2]) < 1e-9 * times[2]
    assert abs(times[0] - times[2]) < 1e-6 * times[2]


@pytest.mark.parametrize("x0", [(2.0, 0.0), (-0.3, 1.5), (0.01, -0.4)])
def test_settling_time_obeys_the_dilation_identity(x0):
    """T(eps^r x0) = eps^(-k) T(x0) (Lemma 1). The integrator sees the
    dilated state as a new problem (its stages are relative to where it
    starts, not to x0), so agreement is a check, not an identity of the
    code; to 1e-9 relative, the accuracy the step tolerance gives."""
    law = ScalarFIDC(50.0, 25.0, A1, A2)
    T = law.flow(*x0)
    assert T > 0
    for eps in (1e-3, 0.2, 7.0):
        T_eps = law.flow(eps**R1 * x0[0], eps**R2 * x0[1])
        np.testing.assert_allclose(T_eps, eps ** (-K) * T, rtol=1e-9)


@pytest.mark.parametrize("c", [0.3, 2.0, 11.0])
def test_settling_time_obeys_the_gain_scaling_identity(c):
    """(c^2 kp, c^(2-a2) kd) from (e0, c de0) runs e(c t): T / c."""
    e0, de0 = 0.7, -0.9
    T = ScalarFIDC(40.0, 20.0, A1, A2).flow(e0, de0, tol=1e-4)
    fast = ScalarFIDC(c**2 * 40.0, c ** (2 - A2) * 20.0, A1, A2)
    np.testing.assert_allclose(fast.flow(e0, c * de0, tol=1e-4), T / c, 1e-9)


def test_settling_time_agrees_with_the_sampled_loop_as_dt_shrinks():
    """The loop at dt is the continuous error up to the hold's O(dt)
    shift and the sample grid (one period); Richardson over dt and dt/2
    removes the first, leaving |error| < dt (RICHARDSON_ATOL)."""
    ctrl = paper_controllers()["FIDC"]
    e0, de0 = design.initial_errors(ctrl.robot, PaperTrajectory(), Q0)
    T = design.settling_time(ctrl, e0, de0, tol=1e-3)
    dt = 1e-3
    sim = [
        np.array(
            ftc.metrics.settling_time(
                ftc.simulate(
                    ctrl.robot, ctrl, PaperTrajectory(), Q0, t_final=2.0, dt=h
                ),
                1e-3,
            )
        )
        for h in (dt, dt / 2)
    ]
    assert np.all(np.abs(2 * sim[1] - sim[0] - T) < RICHARDSON_ATOL * dt)


def test_settling_to_zero_is_later_than_to_a_tolerance():
    ctrl = paper_controllers()["FIDC"]
    exact = design.settling_time(ctrl, [2.0, -1.0])
    to_tol = design.settling_time(ctrl, [2.0, -1.0], tol=1e-3)
    assert np.all(to_tol < exact) and np.all(np.isfinite(exact))
    assert np.all(design.settling_time(ctrl, 0.0) == 0.0)


def test_settling_time_refuses_what_it_cannot_compute(paper_arm):
    with pytest.raises(TypeError, match="needs an FIDC"):
        design.settling_time(paper_controllers()["IDC"], [1.0, 1.0])
    with pytest.warns(UserWarning, match="not homogeneous"):
        odd = ftc.FIDC(paper_arm, Kp=1.0, Kd=1.0, a1=0.5, a2=0.5)
    with pytest.raises(ftc.GainError, match="a2 = 2 a1/"):
        design.settling_time(odd, [1.0, 1.0])
    fidc = paper_controllers()["FIDC"]
    with pytest.raises(ftc.ShapeError, match="nv=2"):
        design.settling_time(fidc, [1.0, 1.0, 1.0])
    with pytest.raises(ftc.SettingError, match="tol=-1"):
        design.settling_time(fidc, [1.0, 1.0], tol=-1)
    with pytest.raises(ftc.SettingError, match=r"e0\[1\]=nan"):
        design.settling_time(fidc, [1.0, np.nan])


def test_error_trajectory_matches_the_flow_and_ends_at_zero():
    t = np.linspace(0.0, 3.0, 301)
    e, de, _ = design.error_trajectory(50.0, 25.0, A1, A2, 2.0, 0.0, t)
    assert e[0] == 2.0 and de[0] == 0.0
    T = ScalarFIDC(50.0, 25.0, A1, A2).flow(2.0, 0.0)
    assert np.all(e[t > T] == 0.0)
    # de is e's derivative: compare with central differences, whose
    # error h^2/6 |e'''| < 1e-4 * 1e2 for h = 1e-2 where e''' ~ 1e2.
    np.testing.assert_allclose(
        np.gradient(e, t)[5:50], de[5:50], atol=1e-2, rtol=0
    )


# -- fidc_gains_for -------------------------------------------------------
# Richardson over dt and dt/2: the sample grid puts each settling time
# within [0, h) after the grid-free one, so 2 T(dt/2) - T(dt) is within
# (-dt, dt) of it; the remainder of the hold's shift is O(dt^2): that
# shift is at most 16 dt here (Panda joint 1) and the same in units of dt
# at 1 and 0.5 ms to the sample, so its nonlinear part is < 0.1 dt.
RICHARDSON_ATOL = 1.1  # [periods]


def _richardson_settling(robot, ctrl, traj, q0, v0, tol, dt, t_final):
    out = []
    for h in (dt, dt / 2):
        ro = ftc.simulate(robot, ctrl, traj, q0, v0, t_final=t_final, dt=h)
        out.append(np.array(ftc.metrics.settling_time(ro, tol), float))
    return 2 * out[1] - out[0]


def test_designed_gains_settle_the_paper_arm_at_the_specification():
    """The sampled settling time, extrapolated to dt -> 0 over dt and dt/2
    (the hold's shift is O(dt)), meets T* within the grid's one period
    (RICHARDSON_ATOL)."""
    robot, traj = ftc.load_robot("paper_2dof"), PaperTrajectory()
    d = design.fidc_gains_for(robot, traj, Q0, settling_time=0.6, tol=1e-3)
    np.testing.assert_allclose(d.predicted, 0.6)
    T = _richardson_settling(
        robot, d.controller(robot), traj, Q0, None, 1e-3, 1e-3, 1.5
    )
    assert np.all(np.abs(T - 0.6) < RICHARDSON_ATOL * 1e-3), T
    # The design is the paper's gains' own scaling: with damping equal to
    # each joint's kd / kp^(2/3), c = sqrt(Kp / kp_design) reproduces them.
    paper = GAINS["fidc"]
    z = np.array(paper["Kd"]) / np.array(paper["Kp"]) ** ((2 - A2) / 2)
    for j in range(2):
        dj = design.fidc_gains_for(
            robot, traj, Q0, settling_time=0.6, damping=float(z[j])
        )
        ctrl = dj.controller(robot)
        T_j = design.settling_time(ctrl, dj.e0, dj.de0)
        np.testing.assert_allclose(T_j[j], 0.6, rtol=1e-9)


@pytest.fixture(scope="module")
def panda():
    return ftc.load_robot("panda", locked_joints=["panda_finger_joint1"])


@pytest.fixture(scope="module")
def panda_setup(panda):
    from finite_time_ctrl.cli._reference import center_and_span

    center, span = center_and_span(panda)
    traj = Sinusoid(panda, np.minimum(0.3, 0.4 * span), 2.0, center=center)
    ref = traj(0.0)
    # Different errors per joint; the robot starts with the reference's
    # velocity (a velocity error is covered on the paper arm and the CLI).
    q0 = panda.integrate(ref.q, np.linspace(0.05, 0.2, panda.nv))
    return traj, q0, ref.v


def test_designed_gains_settle_every_joint_of_a_7dof_arm(panda, panda_setup):
    traj, q0, v0 = panda_setup
    d = design.fidc_gains_for(panda, traj, q0, v0, settling_time=0.4, tol=1e-3)
    assert np.unique(np.round(d.Kp, 6)).size == panda.nv  # per joint
    T = _richardson_settling(
        panda, d.controller(panda), traj, q0, v0, 1e-3, 1e-3, 0.8
    )
    assert np.all(np.abs(T - 0.4) < RICHARDSON_ATOL * 1e-3), T


def test_gains_design_refuses_bad_specifications(paper_arm):
    traj = PaperTrajectory()
    with pytest.raises(ftc.SettingError, match="settling_time=0"):
        design.fidc_gains_for(paper_arm, traj, Q0, settling_time=0)
    with pytest.raises(ftc.GainError, match=r"open interval \(0, 1\)"):
        design.fidc_gains_for(paper_arm, traj, Q0, settling_time=1, a1=1.0)
    with pytest.raises(ftc.GainError, match="damping=-1"):
        design.fidc_gains_for(paper_arm, traj, Q0, settling_time=1, damping=-1)
    with pytest.raises(ftc.ShapeError, match="nq=2"):
        design.fidc_gains_for(paper_arm, traj, [1.0], settling_time=1)
    with pytest.raises(ftc.SettingError, match=r"q0\[1\]=nan"):
        design.fidc_gains_for(paper_arm, traj, [1.0, np.nan], settling_time=1)


# -- effort budget --------------------------------------------------------
def test_effort_budget_design_fits_and_5_percent_faster_does_not(
    panda, panda_setup
):
    traj, q0, v0 = panda_setup
    d = design.fidc_gains_for(panda, traj, q0, v0, settling_time=0.5)
    res = design.fastest_within_effort(
        panda, traj, q0, d, budget=0.8, t_final=0.6, dt=1e-3, v0=v0
    )
    cap = 0.8 * panda.effort_limit
    np.testing.assert_allclose(res.limit, cap)
    assert np.all(res.simulated_peak <= cap)
    assert res.bracket[1] / res.bracket[0] - 1 <= 2e-3
    peaks = []
    for c in (res.speedup, 1.05 * res.speedup):
        ro = ftc.simulate(
            panda,
            d.controller(panda, c),
            traj,
            q0,
            v0,
            t_final=0.6,
            dt=1e-3,
        )
        peaks.append(np.abs(ro.tau).max(axis=0))
    np.testing.assert_allclose(peaks[0], res.simulated_peak, rtol=1e-12)
    assert np.all(peaks[0] <= cap)
    assert np.any(peaks[1] > cap)
    # The exact-model prediction is the continuous loop: the sampled one
    # starts from the same torque and departs by the hold's O(dt), a few
    # percent of a peak reached in the transient.
    np.testing.assert_allclose(res.predicted_peak, res.simulated_peak, 0.05)


def test_effort_budget_refuses_what_has_no_limit(paper_arm):
    d = design.fidc_gains_for(
        paper_arm, PaperTrajectory(), Q0, settling_time=1.0
    )
    kw = dict(t_final=0.1, dt=1e-3)
    with pytest.raises(ftc.SettingError, match=r"in \(0, 1\]; got 1.5"):
        design.fastest_within_effort(
            paper_arm, PaperTrajectory(), Q0, d, budget=1.5, **kw
        )
    with pytest.raises(ftc.SettingError, match="finite limit > 0"):
        design.fastest_within_effort(
            paper_arm,
            PaperTrajectory(),
            Q0,
            d,
            budget=0.5,
            limits=[10.0, 0.0],
            **kw,
        )
    with pytest.raises(ftc.SettingError, match="slowest speed-up"):
        design.fastest_within_effort(
            paper_arm,
            PaperTrajectory(),
            Q0,
            d,
            budget=0.5,
            limits=[1e-3, 1e-3],
            **kw,
        )


# -- the sampled floor ----------------------------------------------------
def test_floor_prediction_holds_at_another_period():
    """Predicted from 1 ms with the exponent 1/a1 = 2, the floor at 2 ms
    and 0.5 ms. The theory test fits that exponent to within 0.5 over a
    factor 8, so over a factor 2 the prediction may be off by 2^0.5."""
    ctrl = paper_controllers()["FIDC"]
    floors = {}
    for dt in (5e-4, 1e-3, 2e-3):
        ro = ftc.simulate(
            ctrl.robot, ctrl, PaperTrajectory(), Q0, t_final=5.0, dt=dt
        )
        floors[dt] = design.measured_floor(ro, 4.0)
    for dt in (5e-4, 2e-3):
        pred = design.predicted_floor(floors[1e-3], 1e-3, dt, A1)
        ratio = floors[dt] / pred
        assert np.all((ratio > 2**-0.5) & (ratio < 2**0.5)), ratio
    # The largest period for 1e-8 rad lies below the one measured to miss
    # it and above the one whose prediction meets it with margin.
    assert floors[5e-4].max() > 1e-8
    dt_max = design.largest_period(floors[1e-3], 1e-3, 1e-8, A1)
    assert dt_max < 5e-4
    pred = design.predicted_floor(floors[1e-3], 1e-3, dt_max, A1)
    np.testing.assert_allclose(pred.max(), 1e-8, rtol=1e-12)
    assert design.floor_exponent(A1, tracking=False) == 4.0
    with pytest.raises(ftc.SettingError, match="accuracy"):
        design.largest_period(floors[1e-3], 1e-3, 0.0, A1)
