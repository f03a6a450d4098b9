"""Behaviours of Pinocchio that the library relies on or works around."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import finite_time_ctrl as ftc


def test_results_are_fresh_arrays_not_views_of_data():
    """The RK4 stages keep four accelerations alive at once: each call must
    return a new array, not a view of ``data.ddq`` or ``data.tau``."""
    model = pin.buildSampleModelManipulator()
    data = model.createData()
    q, v = pin.neutral(model), np.zeros(model.nv)
    for f in (pin.aba, pin.rnea):
        first = f(model, data, q, v, np.zeros(model.nv))
        kept = first.copy()
        f(model, data, q, v, np.ones(model.nv))
        np.testing.assert_array_equal(first, kept)


def test_aba_refuses_mimic_joints_and_robot_falls_back(paper_arm):
    q = v = tau = np.zeros(2)
    try:
        pin.aba(paper_arm.model, paper_arm.data, q, v, tau)
        refused = False
    except RuntimeError:
        refused = True
    assert refused  # if this ever passes, the Cholesky path can go
    a = paper_arm.forward_dynamics(q, v, tau)
    # At rest, hanging down, with zero torque nothing accelerates.
    np.testing.assert_allclose(a, 0.0, atol=1e-15)


def test_mimic_needs_the_flag():
    """Without ``mimic=True`` the rotor becomes a third, free joint."""
    from finite_time_ctrl._resources import bundled_robots

    path = str(bundled_robots()["paper_2dof"])
    assert pin.buildModelFromUrdf(path).nv == 3
    assert ftc.load_robot("paper_2dof").nv == 2
