"""Metrics on hand-made rollouts whose answers are known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from finite_time_ctrl import Rollout, metrics


def _rollout(e, tau=None, dt=1e-3):
    n = e.shape[0]
    t = np.arange(n) * dt
    tau = np.zeros_like(e) if tau is None else tau
    z = np.zeros_like(e)
    return Rollout(
        t=t,
        q=e.copy(),
        v=z,
        tau=tau,
        q_d=z,
        v_d=z,
        a_d=z,
        e=e,
        de=z,
        settings={"dt": dt},
    )


def test_settling_time_of_an_exponential():
    dt = 1e-3
    t = np.arange(10001) * dt
    e = np.stack([np.exp(-t), -2 * np.exp(-2 * t)], axis=1)
    ro = _rollout(e, dt=dt)
    for tol in (1e-1, 1e-2, 1e-3):
        got = metrics.settling_time(ro, tol)
        # First sample with |e| < tol: t_k > ln(c / tol) / rate.
        for j, (c, rate) in enumerate([(1, 1), (2, 2)]):
            k = math.floor(math.log(c / tol) / rate / dt) + 1
            assert got[j] == pytest.approx(k * dt, abs=1e-12)


def test_settling_time_counts_the_last_excursion():
    e = np.zeros((100, 1))
    e[10] = 1.0
    e[60] = -1.0  # leaves the band again at sample 60
    ro = _rollout(e)
    assert metrics.settling_time(ro, 0.5) == [pytest.approx(61e-3)]


def test_settling_time_is_nan_if_it_ends_outside():
    """A numeric array: NaN, not None, where the joint has not settled;
    the typed figures say so and metrics.json keeps its null."""
    e = np.full((10, 2), 0.1)
    e[:, 1] = 0.0
    got = metrics.settling_time(_rollout(e), 1e-2)
    assert got.dtype == float and np.isnan(got[0]) and got[1] == 0.0
    joint = metrics.joint_metrics(_rollout(e))[0]
    assert math.isnan(joint.settling_time["1e-2"])
    assert not joint.settled("1e-2")
    assert joint.to_dict()["settling_time"]["1e-2"] is None
    assert joint["settling_time"]["1e-2"] is None
    back = metrics.JointMetrics.from_dict(joint.to_dict())
    assert math.isnan(back.settling_time["1e-2"])
    assert back.rms_e == joint.rms_e


def test_settling_time_rejects_bad_tolerance():
    with pytest.raises(ValueError, match="tol must be a finite number > 0"):
        metrics.settling_time(_rollout(np.zeros((3, 1))), -1.0)


def test_peak_torque_and_its_time():
    tau = np.array([[1.0, 0.0], [-5.0, 2.0], [3.0, -7.0]])
    peak, t_peak = metrics.peak_abs_torque(_rollout(np.zeros((3, 2)), tau))
    np.testing.assert_array_equal(peak, [5.0, 7.0])
    np.testing.assert_allclose(t_peak, [1e-3, 2e-3])


def test_smoothness_zero_for_a_ramp_and_known_for_chatter():
    n = 101
    ramp = np.linspace(0, 10, n)[:, None]
    chatter = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)[:, None]
    tau = np.hstack([ramp, chatter])
    d2 = metrics.torque_rms_second_difference(_rollout(np.zeros((n, 2)), tau))
    # A ramp has zero second difference; +-1 alternation gives +-4.
    assert d2[0] == pytest.approx(0.0, abs=1e-12)
    assert d2[1] == pytest.approx(4.0, rel=1e-15)


def test_joint_metrics_layout():
    e = np.array([[1.0, -1.0], [0.5, 0.0], [0.0, 0.0]])
    tau = np.array([[2.0, 3.0], [1.0, 1.0], [0.0, 0.0]])
    joints = metrics.joint_metrics(_rollout(e, tau))
    assert len(joints) == 2
    assert isinstance(joints[0], metrics.JointMetrics)
    assert joints[0].saturation_fraction is None
    assert set(joints[0]) == {
        "tau0",
        "peak_abs_tau",
        "t_peak_abs_tau",
        "settling_time",
        "final_abs_e",
        "final_abs_de",
        "rms_e",
        "rms_tau",
        "tau_rms_second_difference",
    }
    assert list(joints[0]["settling_time"]) == ["1e-2", "1e-3", "1e-4"]
    assert joints[0]["settling_time"]["1e-2"] == pytest.approx(2e-3)
    assert joints[1]["tau0"] == 3.0
    assert joints[0]["rms_e"] == pytest.approx(math.sqrt(1.25 / 3))
    # tau of joint 0 is (2, 1, 0): RMS sqrt(5 / 3).
    assert joints[0]["rms_tau"] == pytest.approx(math.sqrt(5 / 3))
