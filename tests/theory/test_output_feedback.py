"""Theory of output-feedback FIDC: law and observer, one homogeneous system.

Per joint the nominal loop is q'' = a + w, a the law's commanded
acceleration (its torque through the model's forward dynamics at the
estimates) and w the lumped disturbance. With the observer's errors
eps = (q - q_hat, v - v_hat, w - w_hat) and the tracking errors
(e, de) of the true state, for constant w:

    e'    = de
    de''  = -Kp Sig(e - eps1)^a1 - Kd Sig(de - eps2)^a2 + eps3
    eps1' = eps2 - l1 psi1(eps1)
    eps2' = eps3 - l2 psi2(eps1)
    eps3' =      - l3 psi3(eps1),     psi_i(x) = rho Sig(x/rho)^(1 + i d)

homogeneous of degree d with weights (1, 1 + d, 1, 1 + d, 1 + 2 d) when
a1 = 1 + 2 d (docs/real_sensors.md). The right-hand side is built from
the library's own code: the law's torque, the robot's forward dynamics,
the observer's injection.
"""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.disturbances import TorqueDisturbance
from finite_time_ctrl.estimators import HomogeneousObserver
from finite_time_ctrl.mismatch import perturbed
from finite_time_ctrl.sensors import Noise
from finite_time_ctrl.trajectories import Quintic
from tests.theory.closed_loop import A_D, Q_D, V_D, Constant

EPSILONS = (0.3, 0.7, 1.6, 3.0)
W = np.array([0.4, -0.7])  # the lumped disturbance [rad/s^2]: any value
# As in test_homogeneity: the rates are differences of forward dynamics
# (~1e1) and references, with ~1e-14 relative round-off; 1e-9 is two
# orders above it, and a wrong exponent violates the identity at O(1).
RTOL = 1e-9


def _rates(law, observer, robot, x):
    """Return the error system's rates at x = (e, de, eps1, eps2, eps3)."""
    e, de, eps1, eps2, eps3 = x
    q, v = Q_D + e, V_D + de
    q_hat, v_hat, w_hat = q - eps1, v - eps2, W - eps3
    tau = law.torque(q_hat, v_hat, Q_D, V_D, A_D, w=w_hat)
    commanded = robot.forward_dynamics(q_hat, v_hat, tau)
    inj = observer.injection(eps1[None])[:, 0]
    return np.array(
        [
            de,
            commanded + W - A_D,
            eps2 - inj[0],
            eps3 - inj[1],
            -inj[2],
        ]
    )


def _residual(law, observer, robot, weights, degree, rng, n=15):
    """Largest relative violation of f(D x) = eps^d D f(x) (componentwise)."""
    r = np.asarray(weights)[:, None]
    worst = 0.0
    for _ in range(n):
        x = rng.uniform(-0.3, 0.3, (5, robot.nv)) * [
            [1.0],
            [1.0],
            [1e-2],
            [1e-1],
            [1.0],
        ]
        f = _rates(law, observer, robot, x)
        for eps in EPSILONS:
            lhs = _rates(law, observer, robot, eps**r * x)
            rhs = eps ** (degree + r) * f
            worst = max(
                worst, float(np.abs(lhs - rhs).max() / np.abs(rhs).max())
            )
    return worst


@pytest.mark.parametrize("degree", [-0.1, -0.25, -1.0 / 3.0, 0.0])
def test_law_and_observer_are_one_homogeneous_system(degree, paper_arm, rng):
    law = ftc.OutputFeedbackFIDC(
        paper_arm, Kp=[25.0, 16.0], Kd=[10.0, 7.0], degree=degree, rho=1e-3
    )
    d = law.degree
    weights = (1.0, 1.0 + d, 1.0, 1.0 + d, 1.0 + 2.0 * d)
    observer = law.default_estimator()
    assert observer.homogeneity_degree == d
    assert observer.homogeneity_weights == pytest.approx(weights[2:])
    assert _residual(law, observer, paper_arm, weights, d, rng) < RTOL


def test_an_exponent_not_tied_to_the_observer_breaks_it(paper_arm, rng):
    """FIDC's a1 = 0.8 (d = -0.1) with an observer of degree -0.25."""
    law = ftc.OutputFeedbackFIDC(paper_arm, Kp=25.0, Kd=10.0, degree=-0.1)
    observer = HomogeneousObserver(paper_arm, 20.0, degree=-0.25, rho=1e-3)
    for d in (-0.1, -0.25):
        weights = (1.0, 1.0 + d, 1.0, 1.0 + d, 1.0 + 2.0 * d)
        assert _residual(law, observer, paper_arm, weights, d, rng) > 1e-2


def test_the_state_feedback_declaration_holds(paper_arm, rng):
    """With exact estimates the law is FIDC of degree d, weights (1, 1+d)."""
    law = ftc.OutputFeedbackFIDC(paper_arm, Kp=[25.0, 9.0], Kd=10.0)
    r1, r2 = law.homogeneity_weights
    assert r2 == pytest.approx(r1 + law.homogeneity_degree, rel=1e-15)
    assert law.finite_time and law.a2 == pytest.approx(
        2 * law.a1 / (1 + law.a1)
    )
    worst = 0.0
    for _ in range(10):
        e, de = rng.uniform(-0.5, 0.5, (2, 2))
        f = _state_feedback(law, paper_arm, e, de)
        for eps in EPSILONS:
            lhs = _state_feedback(law, paper_arm, eps**r1 * e, eps**r2 * de)
            rhs = eps ** (law.homogeneity_degree + r2) * f
            worst = max(
                worst, float(np.abs(lhs - rhs).max() / np.abs(rhs).max())
            )
    assert worst < RTOL


def _state_feedback(law, robot, e, de):
    q, v = Q_D + e, V_D + de
    tau = law.torque(q, v, Q_D, V_D, A_D, w=np.zeros(2))
    return robot.forward_dynamics(q, v, tau) - A_D


# ----------------------------------------------------------------------
# Finite time with exact positions, on the paper's arm and ftc compare's
# reference: a 0.3 rad quintic over the first second, then rest.


def _reference(robot):
    mid = 0.5 * (robot.lower_position_limit + robot.upper_position_limit)
    traj = Quintic(robot, mid, offset=np.full(robot.nv, 0.3), duration=1.0)
    return traj, robot.integrate(traj(0.0).q, np.full(robot.nv, 0.05))


def _settled_by(rollout, tol):
    """The time from which max |e| stays below tol (inf if it does not)."""
    big = np.flatnonzero(~(np.abs(rollout.e).max(axis=1) < tol))
    if big.size == 0:
        return 0.0
    if big[-1] == rollout.t.size - 1:
        return np.inf
    return float(rollout.t[big[-1] + 1])


@pytest.mark.parametrize("condition", ["mass", "disturbance"])
def test_exact_positions_settle_in_finite_time_despite_the_model(
    paper_arm, condition
):
    """|e| < 1e-9 within 3 s under 20 % more mass or a constant 2 N m.

    The law's default gains. The lumped disturbance is constant at rest
    (gravity's mismatch, or the torque), so the observer's error reaches
    zero and then the law's. The same gains at degree 0 (linear law and
    observer) are the contrast: their slowest mode, about exp(-4 t) with
    Kp = 25, Kd = 10.3, leaves the ~3e-3 rad of the end of the move far
    above 1e-9 rad after 2.5 s of rest.
    """
    traj, q0 = _reference(paper_arm)
    plant, disturbance = paper_arm, None
    if condition == "mass":
        plant = perturbed(paper_arm, mass_scale=1.2)
    else:
        disturbance = TorqueDisturbance(paper_arm, "constant", 2.0)
    times = {}
    defaults = ftc.OutputFeedbackFIDC.default_gains
    for degree in (defaults["degree"], 0.0):
        law = ftc.OutputFeedbackFIDC(
            paper_arm, **{**defaults, "degree": degree}
        )
        ro = ftc.simulate(
            plant,
            law,
            traj,
            q0,
            t_final=3.5,
            dt=1e-3,
            disturbance=disturbance,
            saturate=True,
        )
        times[degree] = _settled_by(ro, 1e-9)
    assert times[defaults["degree"]] <= 3.0
    assert times[0.0] > 3.5 - 1e-9  # never, within the horizon


# ----------------------------------------------------------------------
# Noise: the rest error's exponent in the noise's size.


def test_the_rest_error_scales_with_the_noise_as_the_weights_predict(
    paper_arm,
):
    r"""RMS rest error ~ sigma^(2 / (2 - d)) for white position noise.

    Dilate the error system x -> D_eps x (weights above) and time
    t -> eps^(-d) t: homogeneity maps solutions to solutions, the noise
    n(t) -> eps n, and white noise of intensity S = sigma^2 T becomes one
    of intensity eps^(d - 2) S. So the statistics at S are those at unit
    intensity dilated by eps = S^(1 / (2 - d)): the position error, of
    weight 1, scales as sigma^(2 / (2 - d)). At d = 0 (linear) that is
    sigma^1; at d = -1/4 it is sigma^(8/9). The same noise sequence,
    scaled (common random numbers), removes most of the sampling spread;
    the period (1 ms against a closed-loop time scale of ~50 ms) and the
    finite record leave about a hundredth (measured 2026-12-22: 0.8893
    and 0.8790 for the two joints at d = -1/4, 1.0000 at d = 0): the
    tolerance 0.03 is below half the gap (0.11) between the two cases, so
    either declared law fails the other's exponent. The implicit
    correction is used: the explicit one's discretization effects move
    the exponent by up to 0.035 at this degree. At d = -1/3 the implicit
    correction's set-valued regime is linear, not homogeneous, and the
    exponent is not the dilation's (0.74-0.77 measured).
    """
    mid = 0.5 * (
        paper_arm.lower_position_limit + paper_arm.upper_position_limit
    )
    traj = Constant(mid)
    sigmas = np.logspace(-5.0, -4.0, 4)  # [rad]
    slopes = {}
    for degree in (0.0, -0.25):
        law = ftc.OutputFeedbackFIDC(
            paper_arm,
            Kp=25.0,
            Kd=10.0,
            degree=degree,
            rho=1e-4,
            # At degree 0 both corrections are one (test_homogeneous_
            # observer), and the explicit one is the cheaper.
            discretization="implicit" if degree else "explicit",
        )
        rest = []
        for sigma in sigmas:
            ro = ftc.simulate(
                paper_arm,
                law,
                traj,
                mid,
                t_final=4.0,
                dt=1e-3,
                sensor=Noise(paper_arm, q_noise=sigma, seed=3),
            )
            rest.append(np.sqrt(np.mean(ro.e[ro.t >= 1.0] ** 2, axis=0)))
        rest = np.array(rest)
        slopes[degree] = [
            np.polyfit(np.log(sigmas), np.log(rest[:, j]), 1)[0]
            for j in range(paper_arm.nv)
        ]
    for degree, slope in slopes.items():
        np.testing.assert_allclose(slope, 2.0 / (2.0 - degree), atol=0.03)
