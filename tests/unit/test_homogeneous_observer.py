"""The homogeneous extended state observer, estimators/homogeneous_observer.

Most checks run on a robot whose dynamics is exactly the observer's
model: two prismatic joints in a horizontal plane (no gravity, constant
mass matrix diag(3, 1) kg, no Coriolis terms), so q'' = M^-1 tau is a
double integrator and the plant's RK4 step is exact for it (the
positions are quadratic over each period).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import registry, stage_specs
from finite_time_ctrl.estimators import HomogeneousObserver
from finite_time_ctrl.estimators import observer_gains as gains
from finite_time_ctrl.exceptions import SettingError
from finite_time_ctrl.sensors import Measurement, Sensor

DT = 1e-3  # [s]


@pytest.fixture(scope="module")
def slider():
    """Two masses on perpendicular horizontal rails: a double integrator."""
    model = pin.Model()
    x = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "x")
    model.appendBodyToJoint(
        x, pin.Inertia.FromSphere(3.0, 0.1), pin.SE3.Identity()
    )
    y = model.addJoint(x, pin.JointModelPY(), pin.SE3.Identity(), "y")
    model.appendBodyToJoint(
        y, pin.Inertia.FromSphere(1.0, 0.1), pin.SE3.Identity()
    )
    return ftc.Robot(model, name="slider")


def _drive(observer, robot, torques, *, force=None, q0=None):
    """Run the observer on exact positions of the plant under ``torques``.

    ``force`` is a constant torque the observer does not know [N].
    Returns the true (q, v) and the estimates, each (K, nv).
    """
    plant = ftc.PinocchioPlant(robot)
    q = np.zeros((1, robot.nv)) if q0 is None else q0[None].copy()
    v = np.zeros((1, robot.nv))
    state = observer.init_state(1)
    tau = None
    out = {"q": [], "v": [], "qh": [], "vh": [], "wh": []}
    for k, u in enumerate(torques):
        x, state = observer.estimate(
            Measurement(q, None), tau, state, t=k * DT, dt=DT
        )
        out["q"].append(q[0].copy())
        out["v"].append(v[0].copy())
        out["qh"].append(x.q[0])
        out["vh"].append(x.v[0])
        out["wh"].append(None if x.w is None else x.w[0])
        tau = np.asarray(u, float)[None]
        applied = tau if force is None else tau + force
        q, v = plant.step(q, v, applied, DT)
    return {k: np.array(val) for k, val in out.items()}


def test_degree_zero_poles_sit_at_exp_minus_omega_t():
    omega = np.array([20.0, 55.0])  # [rad/s]
    for n in (2, 3):
        K = gains.discrete_gains(omega, DT, n)
        Phi = gains.flow(DT, n)
        H = np.eye(n)[:1]
        for j, w in enumerate(omega):
            error_map = (np.eye(n) - K[:, j : j + 1] @ H) @ Phi
            # The characteristic polynomial, not eigenvalues: a triple root
            # is ill-conditioned (its computed roots scatter by eps^(1/3)),
            # its coefficients are not.
            want = np.poly([np.exp(-w * DT)] * n)
            np.testing.assert_allclose(
                np.poly(error_map), want, rtol=0, atol=1e-12
            )


def test_a_noiseless_double_integrator_is_tracked_without_error(slider, rng):
    # Degree 0: the prediction, shared by every degree, is what is tested;
    # a negative degree would amplify the round-off innovations on purpose
    # (its injection's gain grows without bound as they shrink).
    obs = HomogeneousObserver(slider, 20.0, degree=0.0)
    torques = rng.normal(0.0, 2.0, (400, 2))  # [N]
    run = _drive(obs, slider, torques)
    # Exact prediction: with the true initial state (at rest, so v_hat = 0
    # is right), every innovation is round-off, ~1e-16 of the positions
    # (~1e-1 m); the estimates follow to a few hundred ulps over 400 steps.
    np.testing.assert_allclose(run["qh"], run["q"], rtol=0, atol=1e-13)
    np.testing.assert_allclose(run["vh"], run["v"], rtol=0, atol=1e-11)
    assert np.abs(run["wh"]).max() < 1e-9


#: The slider's mass matrix: the x rail carries both masses.
MASSES = np.array([4.0, 1.0])  # [kg]


@pytest.mark.parametrize(
    ("degree", "discretization"),
    [(-0.1, "explicit"), (-0.2, "implicit"), (-1.0 / 3.0, "implicit")],
)
def test_a_constant_unknown_force_is_estimated_in_finite_time(
    slider, degree, discretization
):
    obs = HomogeneousObserver(
        slider, 20.0, degree=degree, rho=3e-4, discretization=discretization
    )
    force = np.array([[1.5, -0.4]])  # [N]
    # The commanded torque cancels the force the observer does not know:
    # the plant stays at q = 0 exactly, so round-off does not grow with it.
    run = _drive(obs, slider, -np.repeat(force, 3000, 0), force=force)
    w = force[0] / MASSES  # the acceleration the unknown force causes
    # After 3 s, 60 time constants 1/omega of the linear observer, the
    # disturbance estimate has reached round-off (a linear observer would
    # be ~60^2/2 exp(-60) * 0.4 ~ 6e-24 away: this does not tell them
    # apart; the theory tests do).
    np.testing.assert_allclose(run["wh"][-1], w, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run["vh"][-1], 0.0, atol=1e-12)


def test_the_explicit_correction_chatters_where_the_implicit_one_does_not(
    slider,
):
    """At d = -1/3 the last injection is a sign: explicit chatters."""
    force = np.array([[1.0, 0.5]])
    rho = 1e-4  # [m]
    tails = {}
    for scheme in ("explicit", "implicit"):
        obs = HomogeneousObserver(
            slider, 20.0, degree=-1.0 / 3.0, rho=rho, discretization=scheme
        )
        run = _drive(obs, slider, -np.repeat(force, 3000, 0), force=force)
        tails[scheme] = run["wh"][-500:]
    K3 = gains.discrete_gains(np.full(2, 20.0), DT, 3)[2]
    # Explicit: once converged, each period's innovation is a round-off
    # of either sign and the sign injection moves w_hat by K3 rho, so its
    # spread over the last 0.5 s is of that size (K3 rho = 7.8e-4).
    spread = tails["explicit"].max(0) - tails["explicit"].min(0)
    assert np.all(spread > 0.5 * K3 * rho)
    # Implicit: the innovation after the correction is exactly 0 and the
    # sign term takes the value that keeps it so; that regime's error map
    # has its poles at 0 and exp(-omega T), so w_hat converges there at
    # exp(-omega T) per period (2.5 s after the start, joint 1 is 4.7e-15
    # off) and stands still (to round-off of the 0.25-0.5 m/s^2).
    still = tails["implicit"].max(0) - tails["implicit"].min(0)
    assert np.all(still < 1e-12)
    np.testing.assert_allclose(
        tails["implicit"][-1], force[0] / MASSES, atol=1e-12
    )


def test_the_implicit_set_valued_regime_is_a_stable_linear_map():
    """Its error map (I - g H) Phi has eigenvalues 0 and exp(-omega T)."""
    omega, n = np.array([20.0, 80.0]), 3
    K = gains.discrete_gains(omega, DT, n)
    G = gains.implicit_gains(K, omega, DT)
    Phi, H = gains.flow(DT, n), np.eye(n)[:1]
    for j, w in enumerate(omega):
        g = G[:, -1, j] / G[0, -1, j]
        error_map = (np.eye(n) - np.outer(g, H)) @ Phi
        want = np.poly([0.0, np.exp(-w * DT), np.exp(-w * DT)])
        np.testing.assert_allclose(np.poly(error_map), want, rtol=0, atol=1e-9)
        assert np.all(G[..., j] >= 0)


def test_degree_zero_is_the_linear_observer_in_both_discretizations(
    slider, rng
):
    """At d = 0 the implicit correction equals the explicit one."""
    torques = rng.normal(0.0, 1.0, (300, 2))
    force = np.array([[0.7, 0.2]])
    runs = [
        _drive(
            HomogeneousObserver(slider, 25.0, degree=0.0, discretization=s),
            slider,
            torques,
            force=force,
        )
        for s in ("explicit", "implicit")
    ]
    # The implicit gains are solved so that their linear equivalent is the
    # explicit K; what remains is round-off of that solve.
    for key in ("qh", "vh", "wh"):
        np.testing.assert_allclose(
            runs[0][key], runs[1][key], rtol=1e-9, atol=1e-12
        )


def test_without_the_disturbance_channel_there_is_no_w(slider):
    obs = HomogeneousObserver(slider, 20.0, disturbance=False)
    assert not obs.estimates_disturbance and obs.order == 2
    assert obs.homogeneity_weights == pytest.approx((1.0, 0.9))
    run = _drive(obs, slider, np.ones((50, 2)))
    assert all(w is None for w in run["wh"])


class _NaNVelocity(Sensor):
    """Positions as they are, velocities NaN."""

    def measure(self, q, v, state, *, t, dt):
        return Measurement(q, np.full((q.shape[0], self.robot.nv), np.nan)), (
            state
        )


def test_measured_velocities_are_never_read(paper_arm):
    law = ftc.OutputFeedbackFIDC(paper_arm, Kp=25.0, Kd=10.0)
    traj = ftc.trajectories.PaperTrajectory()
    q0 = traj(0.0).q + 0.05
    kw = dict(t_final=0.3, dt=DT)
    exact = ftc.simulate(paper_arm, law, traj, q0, **kw)
    blind = ftc.simulate(
        paper_arm, law, traj, q0, sensor=_NaNVelocity(paper_arm), **kw
    )
    np.testing.assert_array_equal(exact.tau, blind.tau)


def test_it_is_offered_by_name(paper_arm):
    assert registry.of("estimator").get("homogeneous_observer") is (
        HomogeneousObserver
    )
    obs = stage_specs.build(
        "estimator",
        stage_specs.parse("homogeneous_observer:omega=30:degree=-0.2"),
        paper_arm,
    )
    assert obs.degree == -0.2 and np.all(obs.omega == 30.0)
    assert "omega=[30., 30.]" in repr(obs)
    assert obs.describe()["parameters"]["discretization"] == "explicit"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"omega": 0.0}, r"omega must be > 0 \[rad/s\] on every joint"),
        ({"omega": [1.0, 2.0, 3.0]}, "omega must be a finite number"),
        ({"degree": -0.5}, r"closed interval \[-1/3, 0\] .*; got degree=-0.5"),
        ({"degree": 0.1}, r"closed interval \[-1/3, 0\]"),
        ({"rho": -1e-3}, r"rho must be > 0 \[rad\]"),
        ({"disturbance": "yes"}, "disturbance must be True or False"),
        ({"discretization": "euler"}, "explicit, implicit; got"),
    ],
)
def test_bad_settings_are_refused_by_name(paper_arm, kwargs, match):
    with pytest.raises(SettingError, match=match):
        HomogeneousObserver(paper_arm, **kwargs)


def test_a_bandwidth_too_fast_for_the_period_is_refused(paper_arm):
    obs = HomogeneousObserver(
        paper_arm, omega=[20.0, 1e5], discretization="implicit"
    )
    obs.check_period(1e-6)  # 1e5 rad/s at 1 us is fine
    with pytest.raises(SettingError, match="100000.0 rad/s on joint 1"):
        ftc.simulate(
            paper_arm,
            ftc.IDC(paper_arm, Kp=1.0, Kd=1.0),
            ftc.trajectories.PaperTrajectory(),
            np.zeros(2),
            t_final=0.01,
            dt=DT,
            estimator=obs,
        )
