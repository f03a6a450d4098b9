"""Output-feedback FIDC: a registered law that brings its own observer."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import registry
from finite_time_ctrl.estimators import HomogeneousObserver, IdentityEstimator
from finite_time_ctrl.exceptions import GainError, SettingError
from finite_time_ctrl.sensors import (
    Encoders,
    PositionsOnly,
    VelocityFromPositions,
)
from finite_time_ctrl.trajectories import PaperTrajectory

DT = 1e-3  # [s]


def _law(robot, **changes):
    return ftc.OutputFeedbackFIDC(
        robot, **{**ftc.OutputFeedbackFIDC.default_gains, **changes}
    )


def test_it_is_offered_by_name_with_its_defaults(paper_arm):
    cls = registry.of("law").get("ofidc")
    assert cls is ftc.OutputFeedbackFIDC and cls.label == "OF-FIDC"
    law = cls(paper_arm, **cls.default_gains_for(paper_arm, np.zeros(2)))
    text = repr(law)
    for part in ("Kp=[25., 25.]", "degree=-0.1", "omega=[20., 20.]"):
        assert part in text
    assert "discretization='explicit'" in text and "disturbance=True" in text
    assert law.describe()["parameters"]["rho"] == [1e-4, 1e-4]


def test_its_exponents_follow_the_observers_degree(paper_arm):
    for d in (-1.0 / 3.0, -0.2, -0.1):
        law = _law(paper_arm, degree=d)
        assert law.a1 == pytest.approx(1 + 2 * d)
        assert law.a2 == pytest.approx(2 * law.a1 / (1 + law.a1))
        assert law.homogeneity_degree == pytest.approx(d)
        assert law.homogeneity_weights == pytest.approx((1.0, 1.0 + d))
        assert law.finite_time
        assert law.default_estimator().degree == law.degree
    linear = _law(paper_arm, degree=0.0)
    assert linear.a1 == linear.a2 == 1.0 and not linear.finite_time


def test_the_loop_runs_the_laws_observer_unless_given_another(paper_arm):
    law = _law(paper_arm)
    assert ftc.Pipeline(law).estimator is law.default_estimator()
    assert law.default_estimator() is law.default_estimator()
    other = HomogeneousObserver(paper_arm, 30.0)
    assert ftc.Pipeline(law, estimator=other).estimator is other
    # An estimator that reads velocities needs sensors that give them.
    with pytest.raises(SettingError, match="give positions only"):
        ftc.Pipeline(
            law,
            sensor=Encoders(paper_arm),
            estimator=IdentityEstimator(paper_arm),
        )
    # Other laws keep the measurement itself.
    fidc = ftc.FIDC(paper_arm, Kp=50.0, Kd=25.0, a1=0.5)
    assert fidc.default_estimator() is None
    assert ftc.Pipeline(fidc).estimator.is_identity


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"degree": -0.4}, r"closed interval \[-1/3, 0\]"),
        ({"omega": -1.0}, r"omega must be > 0"),
        ({"Kp": [1.0, -1.0]}, "Kp must be positive definite"),
        ({"discretization": "rk4"}, "discretization must be one of"),
    ],
)
def test_bad_gains_are_refused_by_name(paper_arm, changes, match):
    with pytest.raises(GainError, match=match):
        _law(paper_arm, **changes)


def test_it_tracks_from_encoders_alone(paper_arm):
    """12-bit encoders, no velocity: the error still falls to the counts."""
    law = _law(paper_arm)
    traj = PaperTrajectory()
    q0 = traj(0.0).q + 0.05
    ro = ftc.simulate(
        paper_arm,
        law,
        traj,
        q0,
        t_final=2.0,
        dt=DT,
        sensor=Encoders(paper_arm, 4096),
    )
    # The encoder's step is 2 pi / 4096 = 1.5e-3 rad; the observer
    # averages the staircase, so the error at the end sits below one step.
    assert np.abs(ro.e[-200:]).max() < 2 * np.pi / 4096
    assert ro.settings["pipeline"]["estimator"]["class"] == (
        "finite_time_ctrl.estimators.HomogeneousObserver"
    )


def test_a_batch_repeats_single_rollouts_and_pickles(paper_arm):
    laws = [_law(paper_arm), _law(paper_arm, Kp=16.0)]
    traj = PaperTrajectory()
    q0 = np.tile(traj(0.0).q + 0.05, (2, 1))
    kw = dict(t_final=0.3, dt=DT, sensor=Encoders(paper_arm, 4096))
    batch = ftc.simulate_batch(paper_arm, laws, traj, q0, **kw)
    for law, ro in zip(laws, batch):
        one = ftc.simulate(paper_arm, law, traj, q0[0], **kw)
        np.testing.assert_allclose(ro.tau, one.tau, rtol=1e-12, atol=1e-10)
    again = pickle.loads(pickle.dumps(laws[0]))
    one = ftc.simulate(paper_arm, again, traj, q0[0], **kw)
    np.testing.assert_array_equal(one.tau, batch[0].tau)


def test_the_finite_difference_baseline_condition(paper_arm):
    """condition.velocity_from_positions: no tachometer for the others."""
    from finite_time_ctrl.study.conditions import BUILT_IN

    build = BUILT_IN["velocity_from_positions"].build
    assert build(0.0, paper_arm, seed=0) is None
    chain = build(3.0, paper_arm, seed=0)
    # The measured velocity is dropped, then rebuilt from the positions.
    first, last = chain.stages
    assert isinstance(first, PositionsOnly) and not first.gives_velocity(True)
    assert isinstance(last, VelocityFromPositions) and last.cutoff == 3.0
    with pytest.raises(SettingError, match=r"cutoff >= 0 \[Hz\]"):
        build(-1.0, paper_arm, seed=0)


def test_ftc_compare_runs_it_against_the_real_robot_baselines(paper_arm):
    table = ftc.compare(
        paper_arm,
        ["ofidc", "idc"],
        ["encoders", "quantization"],
        seeds=1,
        t_final=0.2,
    )
    assert table["success"].all()
    assert set(table["controller"]) == {"ofidc", "idc"}
    rough = table.groupby(["scenario", "controller"])[
        "tau_rms_second_difference"
    ].max()
    # IDC on a 3 Hz finite difference of 12-bit positions against IDC on a
    # tachometer: the difference is rough (3.6 against 0.3 N m over 2 s).
    assert rough["encoders", "idc"] > rough["quantization", "idc"]
