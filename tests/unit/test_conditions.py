"""Real conditions as wrappers: composable, seeded, for every controller."""

from __future__ import annotations

import math

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.controllers import (
    NoisySensors,
    TorqueDelay,
    TorqueRateLimit,
    controller_class,
    registered,
)
from finite_time_ctrl.exceptions import SettingError
from finite_time_ctrl.plants import DisturbedPlant, PinocchioPlant
from finite_time_ctrl.trajectories import PaperTrajectory

DT = 1e-3  # [s]
T_FINAL = 0.2  # [s]


def _law(robot, name):
    cls = controller_class(name)
    return cls(robot, **cls.default_gains_for(robot, np.zeros(robot.nv)))


def _wrapped(inner):
    """Every condition at once, composed."""
    sensed = NoisySensors(
        inner, dt=DT, q_noise=1e-4, counts=2**16, velocity_cutoff=200.0
    )
    return TorqueRateLimit(TorqueDelay(sensed, periods=2), rate=1e4, dt=DT)


@pytest.mark.parametrize("name", sorted(registered()))
def test_every_controller_runs_wrapped_alone_and_in_a_batch(paper_arm, name):
    ctrl = _wrapped(_law(paper_arm, name))
    traj = PaperTrajectory()
    q0 = traj(0.0).q
    one = ftc.simulate(paper_arm, ctrl, traj, q0, t_final=T_FINAL, dt=DT)
    assert one.success and np.all(np.isfinite(one.tau))
    batch = ftc.simulate_batch(
        paper_arm, ctrl, traj, np.tile(q0, (3, 1)), t_final=T_FINAL, dt=DT
    )
    assert all(r.success for r in batch)
    # Members draw independent noise: their torques differ.
    assert not np.array_equal(batch[0].tau, batch[1].tau)
    assert ctrl.label == controller_class(name).label


def test_noise_is_reproducible_from_its_seed(paper_arm):
    traj = PaperTrajectory()
    q0 = traj(0.0).q

    def run(seed):
        ctrl = NoisySensors(
            _law(paper_arm, "fidc"), dt=DT, q_noise=1e-3, seed=seed
        )
        return ftc.simulate(paper_arm, ctrl, traj, q0, t_final=0.05, dt=DT)

    a, b, c = run(1), run(1), run(2)
    np.testing.assert_array_equal(a.tau, b.tau)
    assert not np.array_equal(a.tau, c.tau)


def test_quantization_puts_measurements_on_the_encoder_grid(paper_arm, rng):
    counts = 4096
    ctrl = NoisySensors(_law(paper_arm, "idc"), dt=DT, counts=counts)
    q = rng.uniform(-3, 3, (5, 2))
    v = rng.uniform(-1, 1, (5, 2))
    q_m, v_m = ctrl.measure(q, v, ctrl.init_state(5))
    step = 2 * math.pi / counts
    ticks = q_m / step
    np.testing.assert_allclose(ticks, np.round(ticks), rtol=0, atol=1e-9)
    assert np.all(np.abs(q_m - q) <= step / 2 + 1e-15)
    np.testing.assert_array_equal(v_m, v)  # no velocity noise asked


def test_velocity_from_finite_differences_ignores_the_true_velocity(
    paper_arm,
):
    ctrl = NoisySensors(
        _law(paper_arm, "idc"), dt=DT, velocity_cutoff=math.inf
    )
    q0, q1 = np.array([[0.1, 0.2]]), np.array([[0.1003, 0.1998]])
    junk = np.array([[55.0, -55.0]])
    s = ctrl.init_state(1)
    s = ctrl.update_state(s, DT, q0, junk, q0, junk, junk)
    _, v_m = ctrl.measure(q1, junk, s)
    # cutoff inf: alpha = 0, the raw difference (q1 - q0) / dt.
    np.testing.assert_allclose(v_m, (q1 - q0) / DT, rtol=1e-9)


def test_delay_applies_the_torque_computed_d_periods_earlier(paper_arm):
    inner = _law(paper_arm, "fidc")
    d = 3
    traj = PaperTrajectory()
    r = ftc.simulate(
        paper_arm,
        TorqueDelay(inner, periods=d),
        traj,
        traj(0.0).q + 0.05,
        t_final=0.05,
        dt=DT,
    )
    for k in range(len(r)):
        j = max(k - d, 0)
        ref = traj(r.t[j])
        # The wrapper delays what the law's batch method computed (the
        # one-state torque() runs on the engine: equal to 1e-12, not bit
        # for bit).
        expected = inner.torques(
            r.q[j][None], r.v[j][None], ref.q[None], ref.v[None], ref.a[None]
        )[0]
        np.testing.assert_array_equal(r.tau[k], expected)


def test_rate_limit_bounds_every_change_of_torque(paper_arm):
    rate = 200.0  # [N m / s]
    ctrl = TorqueRateLimit(_law(paper_arm, "fidc"), rate=rate, dt=DT)
    traj = PaperTrajectory()
    r = ftc.simulate(
        paper_arm, ctrl, traj, traj(0.0).q + 0.2, t_final=0.1, dt=DT
    )
    change = np.abs(np.diff(r.tau, axis=0))
    # Clipping to last +- rate dt is exact up to one rounding of the sum.
    assert change.max() <= rate * DT * (1 + 1e-12)
    assert change.max() > 0.5 * rate * DT  # the limit was active


def test_wrappers_refuse_bad_settings_naming_them(paper_arm):
    inner = _law(paper_arm, "idc")
    with pytest.raises(SettingError, match="periods must be an integer >= 1"):
        TorqueDelay(inner, periods=0)
    with pytest.raises(SettingError, match="counts must be an integer"):
        NoisySensors(inner, dt=DT, counts=0)
    with pytest.raises(SettingError, match="q_noise must be finite"):
        NoisySensors(inner, dt=DT, q_noise=-1.0)
    with pytest.raises(SettingError, match="rate must be > 0"):
        TorqueRateLimit(inner, rate=0.0, dt=DT)
    ctrl = TorqueRateLimit(inner, rate=1.0, dt=DT)
    with pytest.raises(SettingError, match="built for dt=0.001"):
        ftc.simulate(
            paper_arm,
            ctrl,
            PaperTrajectory(),
            np.zeros(2),
            t_final=0.01,
            dt=2e-3,
        )


def test_disturbed_plant_feels_the_torque_the_controller_does_not(paper_arm):
    d = np.array([0.0, 1.5])
    plant = PinocchioPlant(paper_arm)
    disturbed = DisturbedPlant(plant, d)
    q, v = np.array([[0.2, 0.3]]), np.array([[0.1, -0.1]])
    tau = np.array([[1.0, 2.0]])
    for a, b in zip(
        disturbed.step(q, v, tau, DT), plant.step(q, v, tau + d, DT)
    ):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(SettingError, match=r"shape \(2,\)"):
        DisturbedPlant(plant, [1.0])
