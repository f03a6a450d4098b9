"""Measurement delay and time-varying torque disturbances, as wrappers."""

from __future__ import annotations

import math

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.controllers import (
    MeasurementDelay,
    TorqueDisturbance,
    controller_class,
    registered,
)
from finite_time_ctrl.exceptions import SettingError
from finite_time_ctrl.trajectories import PaperTrajectory

DT = 1e-3  # [s]


def _law(robot, name):
    cls = controller_class(name)
    return cls(robot, **cls.default_gains_for(robot, np.zeros(robot.nv)))


def _run(robot, ctrl, t_final=0.1):
    traj = PaperTrajectory()
    q0 = traj(0.0).q + 0.05
    return ftc.simulate(robot, ctrl, traj, q0, t_final=t_final, dt=DT)


@pytest.mark.parametrize("d", [1, 3])
def test_the_law_sees_the_state_d_periods_old(paper_arm, d):
    inner = _law(paper_arm, "idc")
    ro = _run(paper_arm, MeasurementDelay(inner, periods=d))
    for k in range(len(ro.t)):
        old = max(k - d, 0)
        expected = inner.torque(
            ro.q[old], ro.v[old], ro.q_d[k], ro.v_d[k], ro.a_d[k]
        )
        # The same law on the same numbers: equal to rounding.
        np.testing.assert_allclose(ro.tau[k], expected, rtol=1e-12, atol=0)


def test_a_stateful_law_advances_on_what_it_saw(paper_arm):
    """PID integrates the delayed error: its integral lags by d periods."""
    inner = _law(paper_arm, "pid")
    d = 4
    late = _run(paper_arm, MeasurementDelay(inner, periods=d), t_final=0.05)
    state = inner.init_state(1)
    for k in range(len(late.t)):
        old = max(k - d, 0)
        args = (late.q[old][None], late.v[old][None])
        ref = (late.q_d[k][None], late.v_d[k][None], late.a_d[k][None])
        tau = inner.torques(*args, *ref, state)[0]
        np.testing.assert_allclose(late.tau[k], tau, rtol=1e-12, atol=1e-12)
        state = inner.update_state(state, DT, *args, *ref)


@pytest.mark.parametrize("periods", [0, -1, 1.5, True, "2"])
def test_measurement_delay_refuses_a_bad_delay(paper_arm, periods):
    with pytest.raises(SettingError, match="periods must be an integer >= 1"):
        MeasurementDelay(_law(paper_arm, "idc"), periods=periods)


def _applied_disturbance(robot, ctrl, inner, t_final=0.1):
    """Return (rollout, tau - inner law's torque at the same samples)."""
    ro = _run(robot, ctrl, t_final)
    own = np.array(
        [
            inner.torque(ro.q[k], ro.v[k], ro.q_d[k], ro.v_d[k], ro.a_d[k])
            for k in range(len(ro.t))
        ]
    )
    return ro, ro.tau - own


def test_a_sine_disturbance_is_sampled_at_t_k(paper_arm):
    inner = _law(paper_arm, "fidc")
    a, f, phase = 3.0, 7.0, 0.4  # [N m], [Hz], [rad]
    ctrl = TorqueDisturbance(
        inner,
        dt=DT,
        kind="sine",
        amplitude=a,
        frequency=f,
        phase=phase,
        joints=[1],
    )
    ro, d = _applied_disturbance(paper_arm, ctrl, inner)
    expected = a * np.sin(2 * math.pi * f * ro.t + phase)
    # tau - law = d up to the rounding of the sum (|tau| < 1e3 N m).
    np.testing.assert_allclose(d[:, 1], expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(d[:, 0], 0.0, rtol=0, atol=1e-9)


def test_an_impulse_lasts_its_width_from_its_start(paper_arm):
    inner = _law(paper_arm, "idc")
    ctrl = TorqueDisturbance(
        inner,
        dt=DT,
        kind="impulse",
        amplitude=-5.0,
        start=0.02,
        width=0.005,
        every=0.05,
        joints="joint1",
    )
    ro, d = _applied_disturbance(paper_arm, ctrl, inner)
    on = np.abs(d[:, 0] + 5.0) < 1e-9
    off = np.abs(d[:, 0]) < 1e-9
    assert np.all(on | off)
    # Pulses at 20-24 ms and 70-74 ms: 5 samples each.
    k = np.flatnonzero(on)
    np.testing.assert_array_equal(k, [*range(20, 25), *range(70, 75)])
    np.testing.assert_allclose(d[:, 1], 0.0, rtol=0, atol=1e-9)


def test_random_disturbance_is_band_limited_seeded_of_its_std(paper_arm):
    inner = _law(paper_arm, "idc")
    a, band = 2.0, 5.0  # [N m], [Hz]

    def signal(seed, n=100_000):
        ctrl = TorqueDisturbance(
            inner, dt=DT, kind="random", amplitude=a, bandwidth=band, seed=seed
        )
        return np.array([ctrl.torque_at(k * DT) for k in range(n)])

    d = signal(1)
    np.testing.assert_array_equal(d[:2000], signal(1, 2000))
    assert not np.allclose(d[:2000], signal(2, 2000))
    # Joints draw their own components.
    assert not np.allclose(d[:, 0], d[:, 1])
    # Time-averaged variance of A sqrt(2/M) sum cos: A^2 (each cos has
    # mean square 1/2); over 100 s the cross terms of components dFHz
    # apart average to ~1/(2 pi dF T), a few per cent in all: 10 %.
    np.testing.assert_allclose(d.std(axis=0), a, rtol=0.1)
    # Spectrum: with a Hann window, power beyond 2 B is leakage only.
    x = d[:, 0] * np.hanning(len(d))
    power = np.abs(np.fft.rfft(x)) ** 2
    freq = np.fft.rfftfreq(len(d), DT)
    assert power[freq > 2 * band].sum() < 1e-6 * power.sum()


@pytest.mark.parametrize("name", sorted(registered()))
def test_every_controller_runs_disturbed_and_late_alone_and_batched(
    paper_arm, name
):
    inner = _law(paper_arm, name)
    ctrl = MeasurementDelay(
        TorqueDisturbance(inner, dt=DT, kind="random", amplitude=1.0),
        periods=2,
    )
    traj = PaperTrajectory()
    q0 = traj(0.0).q
    one = ftc.simulate(paper_arm, ctrl, traj, q0, t_final=0.05, dt=DT)
    batch = ftc.simulate_batch(
        paper_arm, ctrl, traj, np.tile(q0, (2, 1)), t_final=0.05, dt=DT
    )
    assert one.success and all(r.success for r in batch)
    # The disturbance is a function of t: the batch repeats the rollout.
    np.testing.assert_allclose(batch[0].tau, one.tau, rtol=1e-12, atol=1e-9)
    assert ctrl.label == inner.label


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"kind": "ramp"}, "kind must be one of"),
        ({"kind": "sine", "amplitude": math.nan}, "amplitude must be a fin"),
        ({"kind": "sine", "frequency": 0.0}, "frequency must be a finite"),
        ({"kind": "impulse", "width": 1e-4}, "width must be a finite .* >="),
        ({"kind": "impulse", "every": 1e-3}, "every must be"),
        ({"kind": "random", "components": 0}, "components must be an int"),
        ({"kind": "sine", "joints": ["elbow"]}, "no joint named 'elbow'"),
        ({"kind": "sine", "joints": [2]}, r"index in \[0, 1\]"),
    ],
)
def test_torque_disturbance_names_a_bad_setting(paper_arm, options, match):
    options = {"amplitude": 1.0, **options}
    with pytest.raises(SettingError, match=match):
        TorqueDisturbance(_law(paper_arm, "idc"), dt=DT, **options)


def test_repr_shows_the_disturbance(paper_arm):
    ctrl = TorqueDisturbance(
        _law(paper_arm, "idc"), dt=DT, kind="sine", amplitude=2.0
    )
    text = repr(ctrl)
    assert text.startswith("TorqueDisturbance(IDC(")
    assert "kind='sine'" in text and "frequency=1.0" in text
    assert "seed" not in text  # a sine draws nothing


def test_a_step_from_zero_moves_the_arm_as_a_constant_plant_torque(
    paper_arm,
):
    """Cross-check with DisturbedPlant: a step at t = 0 is the same torque
    held over every period, so the two rollouts' states agree to rounding
    (they differ only in where d is added: the law's output or the
    plant's input); Rollout.tau differs by d exactly."""
    from finite_time_ctrl.plants import DisturbedPlant, PinocchioPlant

    inner = _law(paper_arm, "fidc")
    d = np.array([0.0, 1.5])  # [N m]
    step = TorqueDisturbance(
        inner, dt=DT, kind="step", amplitude=1.5, start=0.0, joints=[1]
    )
    traj = PaperTrajectory()
    q0 = traj(0.0).q + 0.05
    a = ftc.simulate(paper_arm, step, traj, q0, t_final=0.3, dt=DT)
    plant = DisturbedPlant(PinocchioPlant(paper_arm), d)
    b = ftc.simulate(plant, inner, traj, q0, t_final=0.3, dt=DT)
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.tau - d, b.tau, rtol=0, atol=1e-9)


def test_a_late_step_starts_at_its_start(paper_arm):
    inner = _law(paper_arm, "idc")
    ctrl = TorqueDisturbance(
        inner, dt=DT, kind="step", amplitude=2.0, start=0.04
    )
    ro, d = _applied_disturbance(paper_arm, ctrl, inner, t_final=0.08)
    on = np.flatnonzero(np.abs(d[:, 0] - 2.0) < 1e-9)
    np.testing.assert_array_equal(on, np.arange(40, 81))
    np.testing.assert_allclose(d[:40], 0.0, rtol=0, atol=1e-9)
