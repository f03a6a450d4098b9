"""Integrators: each fits the order it declares, and is chosen by name."""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.integrators import RK4, Midpoint, SemiImplicitEuler
from finite_time_ctrl.paper import Q0, paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory


@pytest.mark.parametrize("method", [RK4(), Midpoint(), SemiImplicitEuler()])
def test_each_integrator_has_the_order_it_declares(paper_arm, method):
    """Global error at a fixed time falls as h^order with the substeps.

    The torque is held over each 20 ms period, so within a period the
    plant's motion is smooth and the integrator's order shows; the
    reference is the same integrator with 64x the substeps (its own error
    is 64^order times smaller, far below the differences fitted).
    """
    ctrl = paper_controllers(paper_arm)["IDC"]

    def final(substeps):
        ro = ftc.simulate(
            paper_arm,
            ctrl,
            PaperTrajectory(),
            Q0,
            t_final=0.5,
            dt=0.02,
            substeps=substeps,
            integrator=method,
        )
        return np.concatenate([ro.q[-1], ro.v[-1]])

    exact = final(256 if method.order == 1 else 64)
    errors = [np.abs(final(s) - exact).max() for s in (2, 4, 8)]
    slopes = np.diff(np.log(errors)) / np.log(0.5)
    # With h = 10, 5, 2.5 ms the observed slope sits within a few tenths
    # of the asymptotic order (pre-asymptotic terms).
    np.testing.assert_allclose(slopes, method.order, atol=0.4)


def test_integrators_are_chosen_by_name(paper_arm):
    plant = ftc.PinocchioPlant(paper_arm, integrator="midpoint")
    assert isinstance(plant.integrator, Midpoint)
    assert ftc.integrators.get("RK4").order == 4
    with pytest.raises(ftc.SettingError, match="'rk4', 'midpoint', 'euler'"):
        ftc.integrators.get("dopri5")


def test_a_named_integrator_is_recorded_in_the_rollout(paper_arm):
    ctrl = paper_controllers(paper_arm)["FIDC"]
    ro = ftc.simulate(
        paper_arm,
        ctrl,
        PaperTrajectory(),
        Q0,
        t_final=0.01,
        dt=1e-3,
        integrator="euler",
    )
    assert ro.settings["plant"]["integrator"] == "euler"
    assert ro.settings["plant"]["substeps"] == 1
