"""The design of output-feedback FIDC: design/output_feedback and its CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.design import output_feedback as of
from finite_time_ctrl.estimators import observer_gains
from finite_time_ctrl.exceptions import GainError, SettingError
from finite_time_ctrl.trajectories import Quintic


def _compare_reference(robot):
    mid = 0.5 * (robot.lower_position_limit + robot.upper_position_limit)
    traj = Quintic(robot, mid, offset=np.full(robot.nv, 0.3), duration=1.0)
    return traj, robot.integrate(traj(0.0).q, np.full(robot.nv, 0.05))


def test_the_rule_gives_back_the_paper_arms_tuning(paper_arm):
    """The calibration: the defaults are the design for their conditions."""
    traj, q0 = _compare_reference(paper_arm)
    d = of.output_feedback_gains_for(
        paper_arm,
        traj,
        q0,
        settling_time=0.6416117591808395,  # [s]: Kp = 25, Kd = 10.3 to 1e-3
        noise=1e-4,
        counts=4096,
    )
    defaults = ftc.OutputFeedbackFIDC.default_gains
    # The settling time was computed to ~1e-11 relative; SEPARATION and
    # DAMPING are rounded to 4 digits: 1e-3 relative.
    np.testing.assert_allclose(d.law.Kp, defaults["Kp"], rtol=1e-3)
    np.testing.assert_allclose(d.law.Kd, defaults["Kd"], rtol=1e-3)
    np.testing.assert_allclose(d.omega, defaults["omega"], rtol=1e-3)
    np.testing.assert_allclose(d.inertia_ratio, 1 / 1.2, rtol=1e-12)
    # rho is a quarter of sigma = sqrt(1e-8 + (2 pi / 4096)^2 / 12).
    assert d.sigma == pytest.approx(4.54e-4, rel=1e-3)
    np.testing.assert_allclose(d.rho, 0.25 * d.sigma)
    law = d.controller(paper_arm)
    assert law.degree == -0.1 and np.all(law.rho == d.rho)


# Not beta = 1: the triple root, whose computed roots scatter by eps^(1/3).
@pytest.mark.parametrize("beta", [0.2, 0.5, 0.833, 0.99, 1.01, 1.5, 4.0])
def test_the_slowest_root_is_that_of_the_perturbed_polynomial(beta):
    """(s + 1)^3 - (1 - beta): roots from numpy, against the closed form."""
    roots = np.roots([1.0, 3.0, 3.0, beta])
    slowest = -roots.real.max()
    assert of.slowest_root_fraction(beta) == pytest.approx(slowest, abs=1e-6)


def test_the_noise_spread_is_the_observers_stationary_one(rng):
    """Against a Monte-Carlo run of the linear error recursion."""
    omega, sigma, dt = np.array([20.0]), 1e-4, 1e-3
    K = observer_gains.discrete_gains(omega, dt, 3)[:, 0]
    Phi = observer_gains.flow(dt, 3)
    A = (np.eye(3) - np.outer(K, np.eye(3)[0])) @ Phi
    n = rng.normal(0.0, sigma, 200_000)
    eps = np.zeros(3)
    out = np.empty((n.size, 3))
    for k, nk in enumerate(n):
        eps = A @ eps - K * nk
        out[k] = eps
    measured = out[20_000:].std(axis=0)
    # The error's correlation time is ~1/(omega dt) = 50 samples for q and
    # longer for v and w (~150): 180 000 samples are >= 1200 independent
    # ones, whose standard deviation is within 1/sqrt(2 * 1200) = 2 % (one
    # sigma); 10 % is five of those.
    np.testing.assert_allclose(
        measured, of.noise_spread(omega, sigma, dt)[:, 0], rtol=0.1
    )


def test_more_uncertainty_asks_a_faster_observer(paper_arm):
    traj, q0 = _compare_reference(paper_arm)
    kw = dict(settling_time=0.6, noise=1e-4)
    calm = of.output_feedback_gains_for(paper_arm, traj, q0, **kw)
    heavy = of.output_feedback_gains_for(
        paper_arm, traj, q0, mass_uncertainty=0.5, payload=1.0, **kw
    )
    assert np.all(heavy.omega > calm.omega)
    assert np.all(heavy.inertia_ratio < calm.inertia_ratio)
    # The slowest root stays where the rule puts it.
    np.testing.assert_allclose(
        heavy.omega * of.slowest_root_fraction(heavy.inertia_ratio),
        of.SEPARATION / 0.6,
    )


def test_bad_design_inputs_are_refused(paper_arm):
    traj, q0 = _compare_reference(paper_arm)
    with pytest.raises(GainError, match="degree must be < 0"):
        of.output_feedback_gains_for(
            paper_arm, traj, q0, settling_time=1.0, degree=0.0
        )
    with pytest.raises(SettingError, match=r"payload must be >= 0 \[kg\]"):
        of.output_feedback_gains_for(
            paper_arm, traj, q0, settling_time=1.0, payload=-1.0
        )
    with pytest.raises(SettingError, match=r"noise must be >= 0"):
        of.sensor_sigma(-1e-3)


def test_ftc_design_writes_gains_that_ftc_track_reads(tmp_path, capsys):
    out = tmp_path / "design"
    status = main(
        [
            "design",
            "paper_2dof",
            "--controller",
            "ofidc",
            "--settle",
            "0.6",
            "--counts",
            "4096",
            "--noise",
            "1e-4",
            "--quiet",
            "--out",
            str(out),
        ]
    )
    printed = capsys.readouterr().out
    assert status == 0, printed
    report = json.loads((out / "design.json").read_text())
    gains = json.loads((out / "gains.json").read_text())
    assert set(gains) == {"Kp", "Kd", "degree", "omega", "rho"}
    assert report["verified"] is True and report["controller"] == "ofidc"
    assert "slowest root" in printed
    status = main(
        [
            "track",
            "paper_2dof",
            "--controller",
            "ofidc",
            "--gains",
            str(out / "gains.json"),
            "--sensor",
            "encoders:counts=4096",
            "--t-final",
            "0.5",
            "--no-figures",
            "--out",
            str(tmp_path / "track"),
        ]
    )
    assert status == 0
    ro = ftc.Rollout.load(tmp_path / "track" / "rollout.npz")
    assert ro.success
