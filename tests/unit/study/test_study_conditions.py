"""The built-in real conditions as study factors: noise, delay, disturbance.

Each is a wrapper of the library's (tests/unit/test_conditions.py checks
the wrappers); here the study must build it from the factor's value, per
member, with the noise seeded by the member's point and Monte-Carlo seed.
"""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.study import Factor, Study, run_study


def _study(factor, values, controller="idc", seeds=2):
    gains = {
        "idc": {"Kp": 50.0, "Kd": 25.0},
        "fidc": {"Kp": 50.0, "Kd": 25.0, "a1": 0.5},
    }[controller]
    return Study(
        robot="paper_2dof",
        controllers={controller: gains},
        factors=(Factor(f"condition.{factor}", values=values),),
        trajectory={"kind": "paper"},
        t_final=0.3,
        dt=1e-3,
        seeds=seeds,
        seed=5,
    )


def _by(table, factor):
    return {
        (value, seed): rows.sort_values("joint")
        for (value, seed), rows in table.groupby(
            [f"condition.{factor}", "seed"]
        )
    }


def test_position_noise_is_drawn_per_member_seed():
    table = run_study(_study("noise", (0.0, 1e-3)), "in-process")
    assert table["success"].all()
    rows = _by(table, "noise")
    e = {k: r["rms_e"].to_numpy() for k, r in rows.items()}
    # Without noise the two Monte-Carlo seeds are the same rollout.
    np.testing.assert_array_equal(e[(0.0, 0)], e[(0.0, 1)])
    # With noise each seed draws its own: the torques differ.
    t0 = rows[(1e-3, 0)]["tau_rms_second_difference"].to_numpy()
    t1 = rows[(1e-3, 1)]["tau_rms_second_difference"].to_numpy()
    assert not np.allclose(t0, t1)
    # And 1e-3 rad of noise through Kp = 50 roughens IDC's torque far
    # beyond the noiseless loop's.
    assert np.all(
        t0 > 10 * rows[(0.0, 0)]["tau_rms_second_difference"].to_numpy()
    )


def test_a_constant_disturbance_leaves_idc_its_offset():
    """IDC at rest under a torque d: e = -(Kp M)^-1 d (exact model)."""
    table = run_study(_study("disturbance", (0.0, 5.0), seeds=1), "in-process")
    rows = _by(table, "disturbance")
    clean = rows[(0.0, 0)]["final_abs_e"].to_numpy()
    pushed = rows[(5.0, 0)]["final_abs_e"].to_numpy()
    # A 5 N m push on joints whose inertias are O(1) kg m^2 moves IDC
    # (Kp = 50) by O(1e-2) rad, far above the undisturbed 2e-4 at 0.3 s.
    assert np.all(pushed > 10 * clean)


def test_delay_is_a_whole_number_of_periods():
    table = run_study(_study("delay", (0, 3), seeds=1), "in-process")
    rows = _by(table, "delay")
    assert table["success"].all()
    # A delayed torque is an old one: the first samples repeat tau(0).
    assert not np.allclose(
        rows[(0, 0)]["rms_e"].to_numpy(), rows[(3, 0)]["rms_e"].to_numpy()
    )
    bad = run_study(_study("delay", (1.5,), seeds=1), "in-process")
    assert not bad["success"].any()
    assert bad["message"].str.contains("whole number of periods").all()


def test_an_unknown_condition_names_the_known_ones():
    with pytest.raises(ftc.SettingError, match="delay.*disturbance.*noise"):
        _study("friction", (0.0,))
