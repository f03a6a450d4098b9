"""Homogeneity of the nominal error dynamics, Eq. (4) and (14).

For the error system x1 = e, x2 = de, f = (x2, e''(x1, x2)), a dilation of
weights (r1, r2) and degree k requires, for every eps > 0,

    f1(eps^r1 x1, eps^r2 x2) = eps^(k + r1) f1(x)   (so r2 = k + r1), and
    f2(eps^r1 x1, eps^r2 x2) = eps^(k + r2) f2(x).

e'' comes from the library's controller and plant (``closed_loop``).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.paper import paper_controllers
from tests.theory.closed_loop import error_acceleration

EPSILONS = (0.3, 0.7, 1.6, 3.0)


def _residual(ctrl, plant, weights, degree, rng, n=20):
    """Largest relative violation of Eq. (4) over random states and eps."""
    r1, r2 = weights
    worst = 0.0
    for _ in range(n):
        e = rng.uniform(-0.5, 0.5, 2)
        de = rng.uniform(-0.5, 0.5, 2)
        f2 = error_acceleration(ctrl, plant, e, de)
        for eps in EPSILONS:
            lhs = error_acceleration(ctrl, plant, eps**r1 * e, eps**r2 * de)
            rhs = eps ** (degree + r2) * f2
            worst = max(
                worst,
                float(np.abs(lhs - rhs).max() / (np.abs(rhs).max() + 1e-300)),
            )
    return worst


# e'' is the difference of forward dynamics (|M^-1 tau| up to ~1e2) and a_d;
# both carry ~1e-14 relative round-off, so relative to |e''| ~ 1e-1..1e1 the
# identity holds to ~1e-11; rtol 1e-9 is set two orders above that, so
# round-off never fails it while a wrong exponent (errors of O(1)) does.
RTOL = 1e-9


@pytest.mark.parametrize("name", ["FIDC", "IDC", "CTSM", "CFPD+"])
def test_declaration_matches_the_closed_loop(name, paper_arm, rng):
    """A declared dilation holds; a declared None means none on the grid."""
    ctrl = paper_controllers(paper_arm)[name]
    if ctrl.homogeneity_degree is None:
        assert _best_residual(ctrl, paper_arm, rng) > 1e-2
        return
    r1, r2 = ctrl.homogeneity_weights
    k = ctrl.homogeneity_degree
    assert r2 == pytest.approx(k + r1, rel=1e-15)  # the row x1' = x2
    assert _residual(ctrl, paper_arm, (r1, r2), k, rng) < RTOL


def test_fidc_degree_and_weights_are_the_papers(paper_arm):
    for a1 in (0.2, 0.5, 0.8):
        ctrl = ftc.FIDC(paper_arm, Kp=3.0, Kd=2.0, a1=a1)
        assert ctrl.homogeneity_degree == pytest.approx(a1 - 1)
        assert ctrl.homogeneity_weights == pytest.approx((2.0, a1 + 1))
        assert ctrl.homogeneity_degree < 0 and ctrl.finite_time


@pytest.mark.parametrize("a1", [0.2, 0.5, 0.8])
def test_fidc_is_homogeneous_for_other_a1(a1, paper_arm, rng):
    ctrl = ftc.FIDC(paper_arm, Kp=[7.0, 3.0], Kd=[4.0, 2.0], a1=a1)
    assert (
        _residual(
            ctrl,
            paper_arm,
            ctrl.homogeneity_weights,
            ctrl.homogeneity_degree,
            rng,
        )
        < RTOL
    )


def _best_residual(ctrl, plant, rng):
    """Smallest violation over a grid of candidate dilations.

    Weights are defined up to a common factor, so r1 = 2 loses nothing;
    r2 sweeps (0, 4] and the first row fixes k = r2 - r1.
    """
    best = np.inf
    for r2 in np.linspace(0.05, 4.0, 80):
        best = min(best, _residual(ctrl, plant, (2.0, r2), r2 - 2.0, rng, 3))
    return best


def test_fidc_with_another_a2_admits_no_dilation(paper_arm, rng):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        ctrl = ftc.FIDC(paper_arm, Kp=[50, 40], Kd=[25, 20], a1=0.5, a2=0.5)
    assert ctrl.homogeneity_degree is None and not ctrl.finite_time
    # The paper's weights fail ...
    assert _residual(ctrl, paper_arm, (2.0, 1.5), -0.5, rng) > 1e-2
    # ... and so does every other dilation on the grid.
    assert _best_residual(ctrl, paper_arm, rng) > 1e-2


def test_the_grid_finds_fidc_weights(paper_arm, rng):
    """The search used above is not blind: it finds FIDC's dilation."""
    ctrl = paper_controllers(paper_arm)["FIDC"]
    # r2 = 1.5 lies on the grid only approximately (spacing 0.05): the
    # violation there is first order in the grid error, well below 1e-2.
    assert _best_residual(ctrl, paper_arm, rng) < 1e-2
