"""The four controllers against an independent closed form of Eq. (15)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.paper import GAINS, paper_controllers
from tests import closed_form as cf

CLOSED_FORM = {
    "FIDC": lambda *x: cf.fidc(
        *x, np.array([50.0, 40.0]), np.array([25.0, 20.0]), 0.5, 2 / 3
    ),
    "IDC": lambda *x: cf.idc(
        *x, np.array([50.0, 40.0]), np.array([25.0, 20.0])
    ),
    "CTSM": lambda *x: cf.ctsm(
        *x,
        np.full(2, 0.5),
        np.full(2, 1.5),
        np.full(2, 25.0),
        np.full(2, 20.0),
        0.2,
    ),
    "CFPD+": lambda *x: cf.cfpd_plus(
        *x, np.array([50.0, 40.0]), np.array([25.0, 20.0]), 0.5, 2 / 3
    ),
}


@pytest.mark.parametrize("name", list(CLOSED_FORM))
def test_torque_equals_closed_form(name, paper_arm, rng):
    ctrl = paper_controllers(paper_arm)[name]
    for _ in range(100):
        q, qd = rng.uniform(-np.pi, np.pi, (2, 2))
        v, vd = rng.uniform(-4, 4, (2, 2))
        ad = rng.uniform(-20, 20, 2)
        expected = CLOSED_FORM[name](q, v, qd, vd, ad)
        # Torques reach ~1e3 N m; Pinocchio and the closed form differ by
        # round-off of the recursions: 1e-12 relative to the largest term.
        scale = 1.0 + np.abs(expected).max()
        np.testing.assert_allclose(
            ctrl.torque(q, v, qd, vd, ad),
            expected,
            rtol=0,
            atol=1e-12 * scale,
        )


def test_zero_error_gives_the_feedforward(paper_arm, rng):
    """Sig(0) = 0: on the reference every feedback term vanishes."""
    q = rng.uniform(-1, 1, 2)
    v = rng.uniform(-1, 1, 2)
    a = rng.uniform(-1, 1, 2)
    ff = paper_arm.inverse_dynamics(q, v, a)
    for name, ctrl in paper_controllers(paper_arm).items():
        np.testing.assert_allclose(
            ctrl.torque(q, v, q, v, a), ff, rtol=0, atol=1e-12, err_msg=name
        )


def test_damping_enters_every_controller(tmp_path, rng):
    """D v for the inverse-dynamics laws, D v_d for CFPD+ (Eq. 19)."""
    from tests.unit.test_robot import DAMPED

    path = tmp_path / "d.urdf"
    path.write_text(DAMPED)
    damped = ftc.load_robot(path)
    bare = ftc.Robot(damped.model, damping=np.zeros(2))
    D = damped.damping
    q, qd = rng.uniform(-1, 1, (2, 2))
    v, vd, ad = rng.uniform(-1, 1, (3, 2))
    for name in paper_controllers(bare):
        with_d = paper_controllers(damped)[name].torque(q, v, qd, vd, ad)
        without = paper_controllers(bare)[name].torque(q, v, qd, vd, ad)
        term = D * (vd if name == "CFPD+" else v)
        np.testing.assert_allclose(
            with_d - without, term, rtol=0, atol=1e-12, err_msg=name
        )


# --- Gain validation -------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"a1": 1.2}, r"a1 must lie in the open interval \(0, 1\).*a1=1\.2"),
        ({"a1": 0.0}, r"open interval \(0, 1\).*a1=0\.0"),
        ({"a1": float("nan")}, r"a1=nan"),
        ({"Kp": [50.0, -1.0]}, r"Kp must be positive definite.*Kp\[1\]=-1"),
        ({"Kd": [25.0, 0.0]}, r"Kd.*every entry a finite number > 0.*0\.0"),
        ({"Kp": [1.0, 2.0, 3.0]}, r"Kp has shape \(3,\).*nv=2"),
        ({"Kp": [[1.0, 0.5], [0.5, 1.0]]}, r"Kp must be diagonal.*0\.5"),
        ({"a2": 1.5}, r"a2 must lie in the open interval \(0, 1\)"),
    ],
)
def test_fidc_gain_errors(kwargs, match, paper_arm):
    gains = dict(GAINS["fidc"], **kwargs)
    with pytest.raises(ftc.GainError, match=match):
        ftc.FIDC(paper_arm, **gains)


def test_gain_error_is_a_value_error(paper_arm):
    with pytest.raises(ValueError):
        ftc.IDC(paper_arm, Kp=-1.0, Kd=1.0)


def test_fidc_warns_when_a2_breaks_homogeneity(paper_arm):
    gains = dict(GAINS["fidc"], a2=0.5)
    with pytest.warns(UserWarning, match="finite-time proof.*no longer"):
        ctrl = ftc.FIDC(paper_arm, **gains)
    assert ctrl.homogeneity_degree is None
    assert ctrl.finite_time is False


def test_fidc_default_a2(paper_arm):
    ctrl = ftc.FIDC(paper_arm, Kp=1.0, Kd=1.0, a1=0.6)
    assert ctrl.a2 == pytest.approx(1.2 / 1.6, rel=1e-15)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (
            {"gamma": (1.5, 2.0)},
            r"gamma must lie in the open interval "
            r"\(1, 2\).*gamma\[1\]=2\.0",
        ),
        ({"gamma": 0.9}, r"gamma\[0\]=0\.9"),
        ({"r": 1.0}, r"r must lie in the open interval \(0, 1\).*r=1\.0"),
        ({"beta": (0.5, -0.5)}, r"beta.*beta\[1\]=-0\.5"),
        ({"k1": (25.0,)}, r"k1 has shape \(1,\)"),
        ({"k2": 0.0}, r"k2.*> 0"),
    ],
)
def test_ctsm_gain_errors(kwargs, match, paper_arm):
    gains = dict(GAINS["ctsm"], **kwargs)
    with pytest.raises(ftc.GainError, match=match):
        ftc.CTSM(paper_arm, **gains)


def test_cfpd_plus_gain_errors(paper_arm):
    with pytest.raises(ftc.GainError, match=r"a1.*\(0, 1\).*a1=-0\.1"):
        ftc.CFPDPlus(paper_arm, Kp=1.0, Kd=1.0, a1=-0.1)


def test_controller_needs_a_robot():
    with pytest.raises(TypeError, match="load_robot"):
        ftc.IDC(pin.buildSampleModelManipulator(), Kp=1.0, Kd=1.0)


def test_torque_input_shapes_are_checked(paper_arm):
    ctrl = paper_controllers(paper_arm)["FIDC"]
    z = np.zeros(2)
    with pytest.raises(ftc.ShapeError, match=r"q_d has shape \(1,\).*nq=2"):
        ctrl.torque(z, z, np.zeros(1), z, z)
    with pytest.raises(ftc.ShapeError, match=r"a_d has shape \(\).*nv=2"):
        ctrl.torque(z, z, z, z, 0.0)


def test_repr_shows_the_gains(paper_arm):
    c = paper_controllers(paper_arm)
    assert repr(c["IDC"]) == (
        "IDC(robot='paper_2dof', Kp=[50., 40.], Kd=[25., 20.])"
    )
    assert repr(c["FIDC"]).startswith(
        "FIDC(robot='paper_2dof', Kp=[50., 40.], Kd=[25., 20.], a1=0.5, a2=0.6"
    )
    assert "gamma=[1.5, 1.5]" in repr(c["CTSM"]) and "r=0.2" in repr(c["CTSM"])


def test_declarations():
    """What each controller claims; the theory tests check the claims."""
    arm = ftc.load_robot("paper_2dof")
    c = paper_controllers(arm)
    assert c["FIDC"].homogeneity_degree == pytest.approx(-0.5)
    assert c["FIDC"].homogeneity_weights == (2.0, 1.5)
    assert c["FIDC"].finite_time
    assert c["IDC"].homogeneity_degree == 0.0 and not c["IDC"].finite_time
    assert c["CTSM"].homogeneity_degree is None and c["CTSM"].finite_time
    assert c["CFPD+"].homogeneity_degree is None and c["CFPD+"].finite_time


def test_sig_at_zero_and_negative_inputs():
    x = np.array([-4.0, -0.25, 0.0, -0.0, 0.25, 4.0])
    np.testing.assert_array_equal(
        ftc.sig(x, 0.5), [-2.0, -0.5, 0.0, 0.0, 0.5, 2.0]
    )
    np.testing.assert_array_equal(ftc.sig(np.zeros(3), 0.2), 0.0)
    np.testing.assert_array_equal(ftc.sig(x, 1.0), x)
    np.testing.assert_allclose(ftc.sig(-x, 0.7), -ftc.sig(x, 0.7))
