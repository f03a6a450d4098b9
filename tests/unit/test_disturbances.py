"""Disturbances as stages acting in the plant, sampled at t_k and held."""

from __future__ import annotations

import math

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import registry
from finite_time_ctrl.disturbances import DisturbanceSum, TorqueDisturbance
from finite_time_ctrl.exceptions import SettingError
from finite_time_ctrl.plants import PinocchioPlant
from finite_time_ctrl.sensors import MeasurementDelay
from finite_time_ctrl.trajectories import PaperTrajectory
from tests.laws import reference_for

DT = 1e-3  # [s]


def _law(robot, name):
    cls = registry.of("law").get(name)
    return cls(robot, **cls.default_gains_for(robot, np.zeros(robot.nv)))


class _Recording:
    """A plant of the user's that records the torque it is stepped with."""

    def __init__(self, robot):
        self.plant = PinocchioPlant(robot)
        self.nq, self.nv = robot.nq, robot.nv
        self.felt = []

    def step(self, q, v, tau, dt):
        self.felt.append(tau.copy())
        return self.plant.step(q, v, tau, dt)


def _felt(robot, disturbance, t_final=0.1, name="fidc"):
    """Return (rollout, what the plant felt minus the applied torque)."""
    plant = _Recording(robot)
    traj = PaperTrajectory()
    ro = ftc.simulate(
        plant,
        _law(robot, name),
        traj,
        traj(0.0).q + 0.05,
        t_final=t_final,
        dt=DT,
        disturbance=disturbance,
    )
    felt = np.array(plant.felt)[:, 0]  # one row per period k = 0 ... K-1
    return ro, felt - ro.tau[:-1]


def test_a_disturbance_acts_in_the_plant_not_in_the_applied_torque(
    paper_arm,
):
    """Rollout.tau is the actuator's torque; the plant feels tau + d."""
    d = TorqueDisturbance(paper_arm, "constant", [0.0, 1.5])
    ro, extra = _felt(paper_arm, d)
    np.testing.assert_array_equal(extra[:, 0], 0.0)
    np.testing.assert_allclose(extra[:, 1], 1.5, rtol=0, atol=1e-12)
    clean = ftc.simulate(
        paper_arm,
        _law(paper_arm, "fidc"),
        PaperTrajectory(),
        PaperTrajectory()(0.0).q + 0.05,
        t_final=0.1,
        dt=DT,
    )
    assert np.abs(ro.q - clean.q).max() > 1e-6  # and the arm moves under it


def test_a_sine_disturbance_is_sampled_at_t_k(paper_arm):
    a, f, phase = 3.0, 7.0, 0.4  # [N m], [Hz], [rad]
    d = TorqueDisturbance(
        paper_arm, "sine", a, frequency=f, phase=phase, joints=[1]
    )
    ro, extra = _felt(paper_arm, d)
    expected = a * np.sin(2 * math.pi * f * ro.t[:-1] + phase)
    # felt - tau = d up to the rounding of the sum (|tau| < 1e3 N m).
    np.testing.assert_allclose(extra[:, 1], expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(extra[:, 0], 0.0, rtol=0, atol=1e-9)


def test_an_impulse_lasts_its_width_from_its_start(paper_arm):
    d = TorqueDisturbance(
        paper_arm,
        "impulse",
        -5.0,
        start=0.02,
        width=0.005,
        every=0.05,
        joints="joint1",
    )
    _, extra = _felt(paper_arm, d, name="idc")
    on = np.abs(extra[:, 0] + 5.0) < 1e-9
    off = np.abs(extra[:, 0]) < 1e-9
    assert np.all(on | off)
    # Pulses at 20-24 ms and 70-74 ms: 5 samples each.
    np.testing.assert_array_equal(
        np.flatnonzero(on), [*range(20, 25), *range(70, 75)]
    )
    np.testing.assert_allclose(extra[:, 1], 0.0, rtol=0, atol=1e-9)


def test_an_impulse_shorter_than_the_period_is_refused_at_that_period(
    paper_arm,
):
    d = TorqueDisturbance(paper_arm, "impulse", 1.0, width=1.5e-3)
    law = _law(paper_arm, "idc")
    traj = PaperTrajectory()
    ftc.simulate(
        paper_arm, law, traj, traj(0.0).q, t_final=0.01, dt=DT, disturbance=d
    )
    with pytest.raises(SettingError, match="shorter than the control period"):
        ftc.simulate(
            paper_arm,
            law,
            traj,
            traj(0.0).q,
            t_final=0.02,
            dt=2e-3,
            disturbance=d,
        )


def test_random_disturbance_is_band_limited_seeded_of_its_std(paper_arm):
    a, band = 2.0, 5.0  # [N m], [Hz]

    def signal(seed, n=100_000):
        d = TorqueDisturbance(
            paper_arm, "random", a, bandwidth=band, seed=seed
        )
        return np.array([d.torque_at(k * DT) for k in range(n)])

    d = signal(1)
    np.testing.assert_array_equal(d[:2000], signal(1, 2000))
    assert not np.allclose(d[:2000], signal(2, 2000))
    # Joints draw their own components.
    assert not np.allclose(d[:, 0], d[:, 1])
    # Time-averaged variance of A sqrt(2/M) sum cos: A^2 (each cos has
    # mean square 1/2); over 100 s the cross terms of components dF Hz
    # apart average to ~1/(2 pi dF T), a few per cent in all: 10 %.
    np.testing.assert_allclose(d.std(axis=0), a, rtol=0.1)
    # Spectrum: with a Hann window, power beyond 2 B is leakage only.
    x = d[:, 0] * np.hanning(len(d))
    power = np.abs(np.fft.rfft(x)) ** 2
    freq = np.fft.rfftfreq(len(d), DT)
    assert power[freq > 2 * band].sum() < 1e-6 * power.sum()


@pytest.mark.parametrize("name", sorted(registry.of("law").classes()))
def test_every_law_runs_disturbed_and_late_alone_and_batched(paper_arm, name):
    law = _law(paper_arm, name)
    d = TorqueDisturbance(paper_arm, "random", 1.0)
    late = MeasurementDelay(paper_arm, 2)
    traj = reference_for(law)
    q0 = traj(0.0).q
    kw = {"t_final": 0.05, "dt": DT, "disturbance": d, "sensor": late}
    one = ftc.simulate(paper_arm, law, traj, q0, **kw)
    batch = ftc.simulate_batch(paper_arm, law, traj, np.tile(q0, (2, 1)), **kw)
    assert one.success and all(r.success for r in batch)
    # The disturbance is a function of t: the batch repeats the rollout.
    np.testing.assert_allclose(batch[0].tau, one.tau, rtol=1e-12, atol=1e-9)


def test_members_may_have_their_own_disturbance(paper_arm):
    law = _law(paper_arm, "idc")
    traj = PaperTrajectory()
    q0 = np.tile(traj(0.0).q, (3, 1))
    ds = [None, TorqueDisturbance(paper_arm, "constant", 1.0), None]
    batch = ftc.simulate_batch(
        paper_arm, law, traj, q0, t_final=0.05, dt=DT, disturbance=ds
    )
    np.testing.assert_array_equal(batch[0].q, batch[2].q)
    assert np.abs(batch[1].q - batch[0].q).max() > 1e-8
    assert (
        batch[1].settings["disturbance"]["class"].endswith("TorqueDisturbance")
    )
    assert batch[0].settings["disturbance"] is None


def test_disturbances_add(paper_arm):
    a = TorqueDisturbance(paper_arm, "constant", [1.0, 0.0])
    b = TorqueDisturbance(paper_arm, "sine", 2.0, frequency=3.0)
    _, both = _felt(paper_arm, DisturbanceSum([a, b]))
    _, only_b = _felt(paper_arm, b)
    # Not the same rollouts (a moves the arm), so compare d itself.
    t = np.arange(len(both)) * DT
    expected = np.stack(
        [
            1.0 + 2.0 * np.sin(2 * math.pi * 3 * t),
            2.0 * np.sin(6 * math.pi * t),
        ],
        axis=1,
    )
    np.testing.assert_allclose(both, expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(only_b, expected - [1.0, 0.0], atol=1e-9)


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"kind": "ramp"}, "kind must be one of"),
        ({"kind": "sine", "amplitude": math.nan}, "amplitude must be a fin"),
        ({"kind": "sine", "frequency": 0.0}, "frequency must be a finite"),
        ({"kind": "impulse", "width": 0.0}, "width must be a finite .* > 0"),
        ({"kind": "impulse", "every": 1e-3}, "every must be"),
        ({"kind": "random", "components": 0}, "components must be an int"),
        ({"kind": "random", "seed": -1}, "seed must be an integer >= 0"),
        ({"kind": "sine", "joints": ["elbow"]}, "no joint named 'elbow'"),
        ({"kind": "sine", "joints": [2]}, r"index in \[0, 1\]"),
    ],
)
def test_torque_disturbance_names_a_bad_setting(paper_arm, options, match):
    options = {"amplitude": 1.0, **options}
    kind, amplitude = options.pop("kind"), options.pop("amplitude")
    with pytest.raises(SettingError, match=match):
        TorqueDisturbance(paper_arm, kind, amplitude, **options)


def test_repr_and_description_show_the_settings_of_the_kind(paper_arm):
    d = TorqueDisturbance(paper_arm, "sine", 2.0)
    text = repr(d)
    assert text.startswith("TorqueDisturbance(robot='paper_2dof', kind='sine'")
    assert "frequency=1.0" in text
    assert "seed" not in text  # a sine draws nothing
    assert d.describe()["parameters"]["amplitude"] == [2.0, 2.0]
