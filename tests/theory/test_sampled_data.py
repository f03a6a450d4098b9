"""Sampled-data FIDC and implicit CTSM: what they declare, and their floors.

Plain FIDC under a zero-order hold stops at a floor O(T^(1/a1)) in
tracking (test_finite_time.py). SampledFIDC meets, each period, the
output y = e + (T/2) de of one implicit (trapezoidal-position) step of
Eq. (9), predicted on the exact model. What is left per period is what
the law cannot know: the reference at t_k+1, extrapolated from the last
three accelerations (its position error O(T^5), its velocity error
O(T^4), entering y times T/2), and the hold-induced velocity offset
J T^2 / 12, whose jerk J is extrapolated from the last two periods
(error O(T^2) in J, O(T^4) in the offset, times T/2 in y). Every term is
O(T^5) in y per period, and the step is deadbeat in y (the sampled zero
sits at z = 0), so the floor is O(T^5): slope 5 in log-log.
"""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.paper import GAINS, Q0, paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory

PERIODS = (8e-3, 4e-3, 2e-3)  # [s]; at 1 ms link 1 is at rounding


def _run(ctrl, dt, t_final=5.0):
    return ftc.simulate(
        ctrl.robot, ctrl, PaperTrajectory(), Q0, t_final=t_final, dt=dt
    )


def _settling(ro, tol):
    return np.array(ftc.metrics.settling_time(ro, tol), dtype=float)


@pytest.fixture(scope="module")
def arm():
    return ftc.load_robot("paper_2dof")


@pytest.fixture(scope="module")
def sampled(arm):
    """SampledFIDC rollouts of Section 5 by period."""
    return {
        dt: _run(ftc.SampledFIDC(arm, **GAINS["fidc"]), dt)
        for dt in (*PERIODS, 1e-3)
    }


@pytest.fixture(scope="module")
def ctsm_pair(arm):
    """Explicit and implicit CTSM on Section 5 at 1 ms."""
    return (
        _run(paper_controllers(arm)["CTSM"], 1e-3),
        _run(ftc.ImplicitCTSM(arm, **GAINS["ctsm"]), 1e-3),
    )


def _floor(ro, window=1.0):
    late = ro.t >= ro.t[-1] - window
    return np.abs(ro.e[late]).max(axis=0)


# -- SampledFIDC ----------------------------------------------------------
def test_sampled_fidc_meets_its_targets_at_1ms(arm, sampled):
    """Final error <= 1e-10 rad on both links (plain FIDC: 1.4e-11 and
    4.2e-8), settling times within 2 % of plain FIDC's."""
    ro = sampled[1e-3]
    assert np.all(np.abs(ro.e[-1]) <= 1e-10), ro.e[-1]
    plain = _run(paper_controllers(arm)["FIDC"], 1e-3)
    assert np.abs(plain.e[-1, 1]) > 1e-9  # the floor it removes
    for tol in (1e-2, 1e-3, 1e-4):
        T, T_plain = _settling(ro, tol), _settling(plain, tol)
        np.testing.assert_allclose(T, T_plain, rtol=0.02)


def test_sampled_fidc_floor_scales_as_the_discretization_predicts(sampled):
    """Slope 5 (module docstring). Fitted over a factor 4 of T, where the
    floor spans five decades; pre-asymptotic terms move the fit by far
    less than 0.3."""
    floors = np.array([_floor(sampled[dt]) for dt in PERIODS])
    slope = np.polyfit(np.log(PERIODS), np.log(floors), 1)[0]
    np.testing.assert_allclose(slope, 5.0, atol=0.3)


def test_sampled_fidc_declares_fidcs_theory(arm):
    fidc = paper_controllers(arm)["FIDC"]
    law = ftc.SampledFIDC(arm, **GAINS["fidc"])
    assert law.homogeneity_degree == fidc.homogeneity_degree
    assert law.homogeneity_weights == fidc.homogeneity_weights
    assert law.finite_time and fidc.finite_time


def test_the_law_tends_to_fidc_as_the_period_shrinks(arm, rng):
    """The declarations are those of the T -> 0 limit: at a state with no
    history the commanded torque differs from FIDC's by O(T) (a first
    order step), so halving T halves the difference."""
    fidc = paper_controllers(arm)["FIDC"]
    for _ in range(5):
        q, q_d = rng.uniform(-1, 1, (2, 2))
        v, v_d, a_d = rng.uniform(-1, 1, (3, 2))
        tau = fidc.torque(q, v, q_d, v_d, a_d)
        gaps = []
        for T in (1e-4, 5e-5):
            law = ftc.SampledFIDC(arm, **GAINS["fidc"])
            gaps.append(
                np.abs(law.torque(q, v, q_d, v_d, a_d, dt=T) - tau).max()
            )
        # O(T): the ratio is 2 up to the O(T^2) term, < 10 % at 1e-4 s.
        np.testing.assert_allclose(gaps[0] / gaps[1], 2.0, rtol=0.1)
        assert gaps[0] < 1e-1 * np.abs(tau).max()


@pytest.mark.parametrize("law_name", ["sfidc", "ictsm"])
def test_the_implicit_step_is_homogeneous_as_declared(law_name, arm, rng):
    """Polyakov et al.'s consistency: the implicit step of a degree-k
    homogeneous field satisfies Phi_T(D_eps x) = D_eps Phi_(eps^k T)(x).
    FIDC's step must (it declares k and r); CTSM's, which declares no
    homogeneity, must not."""
    cls = {"sfidc": ftc.SampledFIDC, "ictsm": ftc.ImplicitCTSM}[law_name]
    gains = GAINS["fidc" if law_name == "sfidc" else "ctsm"]
    T = 1e-2
    worst = 0.0
    for _ in range(10):
        e, de = rng.uniform(-0.5, 0.5, (2, 1, 2))
        for eps in (0.3, 2.5):
            if law_name == "sfidc":
                k = paper_controllers(arm)["FIDC"].homogeneity_degree
                r1, r2 = paper_controllers(arm)["FIDC"].homogeneity_weights
            else:  # FIDC's weights, to show CTSM's step has none of them
                k, r1, r2 = -0.5, 2.0, 1.5
            law = cls(arm, **gains)
            big = law.implicit_step(eps**r1 * e, eps**r2 * de, T)
            small = law.implicit_step(e, de, eps**k * T)
            for x, y, r in zip(big, small, (r1, r2)):
                worst = max(
                    worst,
                    float(np.abs(x - eps**r * y).max() / np.abs(x).max()),
                )
    if law_name == "sfidc":
        # Two root solves to ~1e-15 relative, each scaled: 1e-9 leaves
        # margin, as the continuous homogeneity test does.
        assert worst < 1e-9
    else:
        assert worst > 1e-3


# -- ImplicitCTSM ---------------------------------------------------------
def _rms_second_difference(ro):
    return np.sqrt(np.mean(np.diff(ro.tau, 2, axis=0) ** 2, axis=0))


def test_implicit_ctsm_meets_its_targets_at_1ms(ctsm_pair):
    """Link 1's torque RMS second difference <= 1 N m (explicit CTSM:
    ~141), settling within 5 % of the explicit law's."""
    explicit, implicit = ctsm_pair
    d2 = _rms_second_difference(implicit)
    assert d2[0] <= 1.0, d2
    assert _rms_second_difference(explicit)[0] > 100.0
    for tol in (1e-2, 1e-3):
        np.testing.assert_allclose(
            _settling(implicit, tol), _settling(explicit, tol), rtol=0.05
        )
    # Finite time, as declared: at rounding level by the end.
    assert np.all(np.abs(implicit.e[-1]) < 1e-10)


def test_implicit_ctsm_does_not_chatter_on_the_sliding_surface(arm, ctsm_pair):
    """Sign changes of s per second once s = 0 has been reached (t >= 3 s,
    after every settling time): the explicit law flips s at every sample
    (1000/s at 1 ms); the implicit one stays on the surface, a handful
    of flips per second at rounding level (|s| ~ 1e-13)."""
    law = paper_controllers(arm)["CTSM"]
    rates = []
    for ro in ctsm_pair:
        late = ro.t >= 3.0
        s = law.sliding_variable(ro.e[late], ro.de[late])
        flips = (np.diff(np.signbit(s), axis=0) != 0).sum(axis=0)
        rates.append(flips / (ro.t[-1] - 3.0))
    explicit, implicit = rates
    assert np.all(explicit > 500)
    assert np.all(implicit < 5)
