"""simulate(): sampled-data loop, RK4 order, divergence, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.paper import paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory

Q0 = [2.0, -1.0]


@pytest.fixture
def fidc(paper_arm):
    return paper_controllers(paper_arm)["FIDC"]


def test_shapes_and_sample_times(paper_arm, fidc):
    ro = ftc.simulate(
        paper_arm, fidc, PaperTrajectory(), Q0, t_final=0.05, dt=1e-3
    )
    assert len(ro) == 51 and ro.t.shape == (51,)
    np.testing.assert_array_equal(ro.t, np.arange(51) * 1e-3)
    for name in ("q", "v", "tau", "q_d", "v_d", "a_d", "e", "de"):
        assert getattr(ro, name).shape == (51, 2), name
    np.testing.assert_array_equal(ro.q[0], Q0)
    np.testing.assert_array_equal(ro.v[0], 0.0)
    np.testing.assert_array_equal(ro.e, ro.q - ro.q_d)
    assert ro.success and ro.status == 0
    assert ro.settings["dt"] == 1e-3 and ro.settings["controller"] == "FIDC"


def test_torque_is_the_controller_at_each_sample(paper_arm, fidc):
    """Zero-order hold: tau[k] is the law evaluated at (q[k], v[k], t_k)."""
    ro = ftc.simulate(
        paper_arm,
        fidc,
        PaperTrajectory(),
        Q0,
        t_final=0.2,
        dt=1e-3,
        substeps=3,
    )
    for k in range(0, len(ro), 17):
        np.testing.assert_array_equal(
            ro.tau[k],
            fidc.torque(ro.q[k], ro.v[k], ro.q_d[k], ro.v_d[k], ro.a_d[k]),
        )


def test_zoh_step_matches_an_independent_rk4(paper_arm, fidc):
    """One interval by the book: RK4 of M^-1 (tau - C v - g), tau held."""
    from tests import closed_form as cf

    def f(x, tau):
        q, v = x[:2], x[2:]
        a = np.linalg.solve(
            cf.mass_matrix(q),
            tau - cf.coriolis_matrix(q, v) @ v - cf.gravity(q),
        )
        return np.concatenate([v, a])

    ro = ftc.simulate(
        paper_arm,
        fidc,
        PaperTrajectory(),
        Q0,
        t_final=0.002,
        dt=1e-3,
        substeps=2,
    )
    x = np.concatenate([ro.q[0], ro.v[0]])
    h = 5e-4
    for _ in range(2):
        k1 = f(x, ro.tau[0])
        k2 = f(x + h / 2 * k1, ro.tau[0])
        k3 = f(x + h / 2 * k2, ro.tau[0])
        k4 = f(x + h * k3, ro.tau[0])
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(ro.q[1], x[:2], rtol=0, atol=1e-13)
    np.testing.assert_allclose(ro.v[1], x[2:], rtol=0, atol=1e-12)


def _unstable():
    """An IDC whose discrete loop is unstable at dt = 10 ms.

    Kd * dt = 10 > 2: the velocity grows about a thousandfold per period
    from 7e4 rad/s after the first, so it leaves the state bound (1e6,
    ``_loop.STATE_BOUND``) after the second period, not the first.
    """
    arm = ftc.load_robot("paper_2dof")
    return arm, ftc.IDC(arm, Kp=1e5, Kd=1e3)


def test_divergence_is_reported_with_time_and_joint():
    arm, ctrl = _unstable()
    with pytest.raises(ftc.SimulationError) as info:
        ftc.simulate(arm, ctrl, PaperTrajectory(), Q0, t_final=5.0, dt=0.01)
    msg = str(info.value)
    assert "diverged at t=" in msg and "joint 'joint" in msg
    assert "reduce dt" in msg
    ro = info.value.rollout
    assert not ro.success and ro.status == -1
    assert 1 < len(ro) < 501
    assert np.all(np.isfinite(ro.q)) and np.all(np.isfinite(ro.v))
    t_fail = float(msg.split("diverged at t=")[1].split(" ")[0])
    assert t_fail == pytest.approx(ro.t[-1] + 0.01)


def test_divergence_without_throw_returns_the_partial_rollout():
    arm, ctrl = _unstable()
    ro = ftc.simulate(
        arm, ctrl, PaperTrajectory(), Q0, t_final=5.0, dt=0.01, throw=False
    )
    assert not ro.success and "diverged" in ro.message
    assert len(ro) < 501


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"dt": 0.0}, ValueError, r"dt must be a finite number > 0"),
        ({"dt": float("nan")}, ValueError, r"dt=nan"),
        ({"t_final": -1.0}, ValueError, r"t_final must be .* > 0"),
        ({"t_final": 0.0105}, ValueError, r"integer multiple of dt"),
        ({"substeps": 0}, ValueError, r"substeps must be an integer in \[1, "),
        ({"substeps": 1.5}, ValueError, r"substeps=1\.5"),
    ],
)
def test_bad_settings(kwargs, error, match, paper_arm, fidc):
    settings = {"t_final": 0.01, "dt": 1e-3}
    settings.update(kwargs)
    with pytest.raises(error, match=match):
        ftc.simulate(paper_arm, fidc, PaperTrajectory(), Q0, **settings)


def test_bad_shapes(paper_arm, fidc):
    with pytest.raises(ftc.ShapeError, match=r"q0 has shape \(3,\)"):
        ftc.simulate(
            paper_arm,
            fidc,
            PaperTrajectory(),
            [1, 2, 3],
            t_final=0.01,
            dt=1e-3,
        )
    with pytest.raises(ftc.ShapeError, match=r"trajectory has nq=3"):
        ftc.simulate(
            paper_arm,
            fidc,
            PaperTrajectory((1, 1, 1), (1, 2, 3)),
            Q0,
            t_final=0.01,
            dt=1e-3,
        )
    with pytest.raises(TypeError, match="Robot or a Plant.*got Model"):
        ftc.simulate(
            paper_arm.model,
            fidc,
            PaperTrajectory(),
            Q0,
            t_final=0.01,
            dt=1e-3,
        )


def test_plant_and_model_may_differ(paper_arm):
    """Model mismatch is one argument away: a heavier plant tracks worse."""
    import pinocchio as pin

    heavy = pin.Model(paper_arm.model)
    heavy.inertias[2] = pin.Inertia(
        2 * heavy.inertias[2].mass,
        heavy.inertias[2].lever,
        2 * heavy.inertias[2].inertia,
    )
    plant = ftc.Robot(heavy, name="heavy")
    ctrl = paper_controllers(paper_arm)["FIDC"]
    exact = ftc.simulate(
        paper_arm, ctrl, PaperTrajectory(), Q0, t_final=3.0, dt=1e-3
    )
    mismatch = ftc.simulate(
        plant, ctrl, PaperTrajectory(), Q0, t_final=3.0, dt=1e-3
    )
    assert np.abs(mismatch.e[-500:]).max() > 100 * np.abs(exact.e[-500:]).max()


def test_rollout_save_load_round_trips_exactly(tmp_path, paper_arm, fidc):
    ro = ftc.simulate(
        paper_arm, fidc, PaperTrajectory(), Q0, t_final=0.1, dt=1e-3
    )
    path = ro.save(tmp_path / "ro")
    assert path.name == "ro.npz"
    back = ftc.Rollout.load(path)
    for name in ("t", "q", "v", "tau", "q_d", "v_d", "a_d", "e", "de"):
        np.testing.assert_array_equal(getattr(back, name), getattr(ro, name))
        assert getattr(back, name).dtype == getattr(ro, name).dtype
    assert back.settings == ro.settings
    assert (back.success, back.status, back.message) == (
        ro.success,
        ro.status,
        ro.message,
    )


def test_load_rejects_other_npz(tmp_path):
    path = tmp_path / "x.npz"
    np.savez(path, t=np.zeros(3))
    with pytest.raises(ValueError, match="not a finite_time_ctrl rollout"):
        ftc.Rollout.load(path)
