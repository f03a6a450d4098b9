"""The stages of the loop: sensors and actuators on one clock, composable,
seeded, for every law."""

from __future__ import annotations

import math

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import registry
from finite_time_ctrl.actuators import (
    Actuator,
    Saturation,
    TorqueDelay,
    TorqueRateLimit,
)
from finite_time_ctrl.exceptions import SettingError
from finite_time_ctrl.sensors import (
    Encoders,
    MeasurementDelay,
    Noise,
    PositionsOnly,
    Quantization,
    Sensor,
    VelocityFromPositions,
)
from finite_time_ctrl.trajectories import PaperTrajectory
from tests.laws import reference_for

DT = 1e-3  # [s]
T_FINAL = 0.2  # [s]


def _law(robot, name):
    cls = registry.of("law").get(name)
    return cls(robot, **cls.default_gains_for(robot, np.zeros(robot.nv)))


def _conditions(robot):
    """Every sensor and actuator condition at once, composed."""
    sensor = [
        Quantization(robot, counts=2**16),
        Noise(robot, q_noise=1e-4),
        VelocityFromPositions(robot, cutoff=200.0),
    ]
    actuator = [TorqueDelay(robot, 2), TorqueRateLimit(robot, rate=1e4)]
    return {"sensor": sensor, "actuator": actuator}


@pytest.mark.parametrize("name", sorted(registry.of("law").classes()))
def test_every_law_runs_with_every_stage_alone_and_in_a_batch(paper_arm, name):
    law = _law(paper_arm, name)
    traj = reference_for(law)
    q0 = traj(0.0).q
    stages = _conditions(paper_arm)
    one = ftc.simulate(
        paper_arm, law, traj, q0, t_final=T_FINAL, dt=DT, **stages
    )
    assert one.success and np.all(np.isfinite(one.tau))
    batch = ftc.simulate_batch(
        paper_arm,
        law,
        traj,
        np.tile(q0, (3, 1)),
        t_final=T_FINAL,
        dt=DT,
        **stages,
    )
    assert all(r.success for r in batch)
    # Members draw independent noise: their torques differ.
    assert not np.array_equal(batch[0].tau, batch[1].tau)


class _Clock(Sensor):
    """A sensor that records the times and periods the loop gives it."""

    def __init__(self, robot, seen):
        super().__init__(robot)
        self.seen = seen

    def measure(self, q, v, state, *, t, dt):
        self.seen.append((t, dt))
        return ftc.sensors.Measurement(q, v), state


class _ClockActuator(Actuator):
    def __init__(self, robot, seen):
        super().__init__(robot)
        self.seen = seen

    def apply(self, tau, state, *, t, dt):
        self.seen.append((t, dt))
        return tau, state


def test_the_loop_gives_every_stage_t_k_and_the_period(paper_arm):
    """One clock: t_k = k T reaches the sensor and the actuator at every
    instant, k = 0 ... K, with the loop's T (the stages hold none)."""
    seen_sensor, seen_actuator = [], []
    law = _law(paper_arm, "idc")
    for dt in (1e-3, 4e-3):
        seen_sensor.clear()
        seen_actuator.clear()
        ftc.simulate(
            paper_arm,
            law,
            PaperTrajectory(),
            np.zeros(2),
            t_final=0.02,
            dt=dt,
            sensor=_Clock(paper_arm, seen_sensor),
            actuator=_ClockActuator(paper_arm, seen_actuator),
        )
        k = np.arange(round(0.02 / dt) + 1)
        for seen in (seen_sensor, seen_actuator):
            np.testing.assert_array_equal([t for t, _ in seen], k * dt)
            assert {p for _, p in seen} == {dt}


class _Counted(ftc.IDC):
    """IDC counting its evaluations (as a plain attribute of a list)."""

    calls: list = []

    def batch_torques(self, *args, **kwargs):
        self.calls.append(1)
        return super().batch_torques(*args, **kwargs)


@pytest.mark.parametrize(
    "actuator",
    [lambda r: TorqueDelay(r, 3), lambda r: TorqueRateLimit(r, rate=50.0)],
)
def test_the_law_is_evaluated_once_per_period_whatever_the_actuator(
    paper_arm, actuator
):
    """The defect: TorqueDelay and TorqueRateLimit, as wrappers, evaluated
    the wrapped law a second time in update_state (2 K + 1 calls)."""
    law = _Counted(paper_arm, Kp=50.0, Kd=25.0)
    _Counted.calls = []
    ftc.simulate(
        paper_arm,
        law,
        PaperTrajectory(),
        np.zeros(2),
        t_final=0.05,
        dt=DT,
        actuator=actuator(paper_arm),
    )
    assert len(_Counted.calls) == 51  # instants 0, 1, ..., 50


def test_noise_is_reproducible_from_its_seed(paper_arm):
    traj = PaperTrajectory()
    q0 = traj(0.0).q

    def run(seed):
        sensor = Noise(paper_arm, q_noise=1e-3, seed=seed)
        return ftc.simulate(
            paper_arm,
            _law(paper_arm, "fidc"),
            traj,
            q0,
            t_final=0.05,
            dt=DT,
            sensor=sensor,
        )

    a, b, c = run(1), run(1), run(2)
    np.testing.assert_array_equal(a.tau, b.tau)
    assert not np.array_equal(a.tau, c.tau)


def test_a_stage_never_changes_the_state_it_is_given(paper_arm, rng):
    sensor = Noise(paper_arm, q_noise=1e-3, v_noise=1e-2, seed=3)
    s0 = sensor.init_state(2)
    kept = dict(s0.generator["state"])
    q, v = rng.uniform(-1, 1, (2, 2, 2))
    (q1, _), s1 = sensor.measure(q, v, s0, t=0.0, dt=DT)
    (q2, _), _ = sensor.measure(q, v, s0, t=0.0, dt=DT)
    assert s0.generator["state"] == kept  # the generator state is untouched
    np.testing.assert_array_equal(q1, q2)  # the same state, the same draw
    (q3, _), _ = sensor.measure(q, v, s1, t=DT, dt=DT)
    assert not np.array_equal(q1, q3)


def test_quantization_puts_measurements_on_the_encoder_grid(paper_arm, rng):
    counts = 4096
    sensor = Quantization(paper_arm, counts)
    q = rng.uniform(-3, 3, (5, 2))
    v = rng.uniform(-1, 1, (5, 2))
    (q_m, v_m), _ = sensor.measure(q, v, None, t=0.0, dt=DT)
    step = 2 * math.pi / counts
    ticks = q_m / step
    np.testing.assert_allclose(ticks, np.round(ticks), rtol=0, atol=1e-9)
    assert np.all(np.abs(q_m - q) <= step / 2 + 1e-15)
    np.testing.assert_array_equal(v_m, v)  # velocities pass unchanged


def test_velocity_from_finite_differences_ignores_the_true_velocity(
    paper_arm,
):
    sensor = VelocityFromPositions(paper_arm, cutoff=math.inf)
    q0, q1 = np.array([[0.1, 0.2]]), np.array([[0.1003, 0.1998]])
    junk = np.array([[55.0, -55.0]])
    _, s = sensor.measure(q0, junk, sensor.init_state(1), t=0.0, dt=DT)
    (_, v_m), _ = sensor.measure(q1, junk, s, t=DT, dt=DT)
    # cutoff inf: alpha = 0, the raw difference (q1 - q0) / dt.
    np.testing.assert_allclose(v_m, (q1 - q0) / DT, rtol=1e-9)


def test_the_filter_constant_follows_the_period(paper_arm):
    """alpha = exp(-2 pi f_c T): at T and 2T the same step of position
    gives the velocities of the two first-order filters."""
    sensor = VelocityFromPositions(paper_arm, cutoff=10.0)
    q0, q1 = np.zeros((1, 2)), np.full((1, 2), 1e-3)
    for dt in (DT, 2 * DT):
        _, s = sensor.measure(q0, q0, sensor.init_state(1), t=0.0, dt=dt)
        (_, v_m), _ = sensor.measure(q1, None, s, t=dt, dt=dt)
        alpha = math.exp(-2 * math.pi * 10.0 * dt)
        np.testing.assert_allclose(v_m, (1 - alpha) * 1e-3 / dt, rtol=1e-12)


@pytest.mark.parametrize("d", [1, 3])
def test_the_law_sees_the_state_d_periods_old(paper_arm, d):
    law = _law(paper_arm, "idc")
    traj = PaperTrajectory()
    ro = ftc.simulate(
        paper_arm,
        law,
        traj,
        traj(0.0).q + 0.05,
        t_final=0.1,
        dt=DT,
        sensor=MeasurementDelay(paper_arm, d),
    )
    for k in range(len(ro.t)):
        old = max(k - d, 0)
        expected = law.torque(
            ro.q[old], ro.v[old], ro.q_d[k], ro.v_d[k], ro.a_d[k]
        )
        np.testing.assert_allclose(ro.tau[k], expected, rtol=1e-12, atol=0)


def test_a_stateful_law_advances_on_what_it_saw(paper_arm):
    """PID integrates the delayed error: its integral lags by d periods."""
    law = _law(paper_arm, "pid")
    d = 4
    traj = PaperTrajectory()
    late = ftc.simulate(
        paper_arm,
        law,
        traj,
        traj(0.0).q + 0.05,
        t_final=0.05,
        dt=DT,
        sensor=MeasurementDelay(paper_arm, d),
    )
    state = law.init_state(1)
    for k in range(len(late.t)):
        old = max(k - d, 0)
        args = (late.q[old][None], late.v[old][None])
        ref = (late.q_d[k][None], late.v_d[k][None], late.a_d[k][None])
        tau = law.batch_torques(*args, *ref, state, dt=DT)[0]
        np.testing.assert_allclose(late.tau[k], tau, rtol=1e-12, atol=1e-12)
        state = law.update_state(state, *args, *ref, dt=DT)


def test_delay_applies_the_torque_computed_d_periods_earlier(paper_arm):
    law = _law(paper_arm, "fidc")
    d = 3
    traj = PaperTrajectory()
    r = ftc.simulate(
        paper_arm,
        law,
        traj,
        traj(0.0).q + 0.05,
        t_final=0.05,
        dt=DT,
        actuator=TorqueDelay(paper_arm, d),
        engine="numpy",
    )
    for k in range(len(r)):
        j = max(k - d, 0)
        ref = traj(r.t[j])
        expected = law.batch_torques(
            r.q[j][None], r.v[j][None], ref.q[None], ref.v[None], ref.a[None]
        )[0]
        np.testing.assert_array_equal(r.tau[k], expected)


def test_rate_limit_bounds_every_change_of_torque_at_the_loops_period(
    paper_arm,
):
    rate = 200.0  # [N m / s]
    limit = TorqueRateLimit(paper_arm, rate=rate)
    traj = PaperTrajectory()
    for dt in (DT, 2 * DT):
        r = ftc.simulate(
            paper_arm,
            _law(paper_arm, "fidc"),
            traj,
            traj(0.0).q + 0.2,
            t_final=0.1,
            dt=dt,
            actuator=limit,
        )
        change = np.abs(np.diff(r.tau, axis=0))
        # Clipping to last +- rate dt is exact up to one rounding of the sum.
        assert change.max() <= rate * dt * (1 + 1e-12)
        assert change.max() > 0.5 * rate * dt  # the limit was active


def test_saturation_is_the_last_stage_and_recorded(paper_arm):
    law = _law(paper_arm, "fidc")
    traj = PaperTrajectory()
    ro = ftc.simulate(
        paper_arm,
        law,
        traj,
        traj(0.0).q + 0.5,
        t_final=0.05,
        dt=DT,
        actuator=[TorqueDelay(paper_arm, 1), Saturation(paper_arm, 5.0)],
    )
    assert np.abs(ro.tau).max() <= 5.0
    assert ro.saturated is not None and ro.saturated.any()
    assert ro.settings["pipeline"]["saturation"]["parameters"]["limit"] == [
        5.0,
        5.0,
    ]


def test_stages_refuse_bad_settings_naming_them(paper_arm):
    with pytest.raises(SettingError, match="periods must be an integer >= 1"):
        TorqueDelay(paper_arm, 0)
    with pytest.raises(SettingError, match="counts must be an integer"):
        Quantization(paper_arm, 0)
    with pytest.raises(SettingError, match="give counts .* or step"):
        Quantization(paper_arm)
    with pytest.raises(SettingError, match="q_noise must be >= 0"):
        Noise(paper_arm, q_noise=-1.0)
    with pytest.raises(SettingError, match="seed must be an integer >= 0"):
        Noise(paper_arm, q_noise=1.0, seed=-5)
    with pytest.raises(SettingError, match="rate must be > 0"):
        TorqueRateLimit(paper_arm, rate=0.0)
    with pytest.raises(SettingError, match="cutoff must be > 0"):
        VelocityFromPositions(paper_arm, cutoff=0.0)
    with pytest.raises(AttributeError, match="Noise is immutable"):
        Noise(paper_arm, q_noise=1.0).seed = 3


def test_positions_only_needs_an_estimator_that_estimates_velocity(
    paper_arm,
):
    law = _law(paper_arm, "idc")
    with pytest.raises(SettingError, match="give positions only"):
        ftc.Pipeline(law, sensor=Encoders(paper_arm, counts=4096))
    with pytest.raises(SettingError, match="give positions only"):
        ftc.Pipeline(
            law, sensor=[Noise(paper_arm, 1e-4), PositionsOnly(paper_arm)]
        )
    # With the velocity differenced from the encoder's positions: runs.
    sensor = [
        Encoders(paper_arm, counts=4096),
        VelocityFromPositions(paper_arm, 30.0),
    ]
    traj = PaperTrajectory()
    ro = ftc.simulate(
        paper_arm, law, traj, traj(0.0).q, t_final=0.1, dt=DT, sensor=sensor
    )
    assert ro.success


def _twin_rollouts(sensor_for, law_name="idc"):
    """IDC on the continuous double pendulum and its bounded twin.

    The same reference (a 0.4 rad quintic about the hanging pose), start
    and seeds; returns the two rollouts.
    """
    out = []
    for name in ("double_pendulum_continuous", "double_pendulum"):
        robot = ftc.load_robot(name)
        law = _law(robot, law_name)
        home = robot.neutral()
        start = robot.integrate(home, np.array([0.3, -0.2]))
        traj = ftc.trajectories.Quintic(
            robot, start, offset=[0.4, 0.4], duration=1.0
        )
        q0 = robot.integrate(traj(0.0).q, np.array([0.05, 0.05]))
        out.append(
            ftc.simulate(
                robot,
                law,
                traj,
                q0,
                t_final=1.5,
                dt=DT,
                sensor=sensor_for(robot),
            )
        )
    return out


@pytest.mark.parametrize(
    "sensor_for",
    [
        lambda r: Noise(r, q_noise=1e-4, seed=4),
        lambda r: [Noise(r, q_noise=1e-4), VelocityFromPositions(r, 200.0)],
        lambda r: Quantization(r, 4096),
        lambda r: [
            Quantization(r, 4096),
            Noise(r, 1e-4, 1e-3),
            VelocityFromPositions(r, 200.0),
        ],
        lambda r: MeasurementDelay(r, 3),
        lambda r: [
            Encoders(r, 4096, noise=1e-5),
            VelocityFromPositions(r, 50),
        ],
    ],
)
def test_sensing_on_continuous_joints_matches_the_bounded_twin(sensor_for):
    """The defect: noise and quantization applied to a continuous joint's
    (cos, sin) took it off the unit circle; IDC's rest error was 0.108 rad
    against 0.00185 on the bounded twin.

    On the manifold the two loops are the same loop: the angle a sensor
    perturbs is recovered from (cos, sin) by atan2 to a few ulps, and the
    same seeds draw the same noise. IDC's closed loop is contracting
    (Lipschitz, exponentially stable), so those ulps (1e-16 rad) are not
    amplified beyond the gain of the loop over the horizon; 1e-9 rad
    bounds the difference of the angles with room for the finite
    differences, which divide them by T (1e-13 rad/s).
    """
    continuous, bounded = _twin_rollouts(sensor_for)
    assert continuous.success and bounded.success
    assert continuous.q.shape[1] == 4 and bounded.q.shape[1] == 2
    np.testing.assert_allclose(continuous.e, bounded.e, rtol=0, atol=1e-9)
    np.testing.assert_allclose(continuous.tau, bounded.tau, rtol=0, atol=1e-6)
    # A measured (cos, sin) stays on the unit circle.
    rest = np.abs(bounded.e[-500:]).max()
    assert rest < 0.02  # the noise, not a distorted error, sets it
