"""Controller.torque for one state runs on the engine's twin of the law."""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl import engine, registry

LAWS = ("fidc", "idc", "ctsm", "cfpd", "pid", "ofidc")


def controller(name, robot):
    cls = registry.of("law").get(name)
    return cls(robot, **cls.default_gains_for(robot, robot.neutral()))


def state(robot, seed):
    rng = np.random.default_rng(seed)
    q = robot.integrate(robot.neutral(), 0.3 * rng.standard_normal(robot.nv))
    q_d = robot.integrate(q, 0.05 * rng.standard_normal(robot.nv))
    v, v_d, a_d = (rng.standard_normal(robot.nv) for _ in range(3))
    return q, v, q_d, v_d, a_d


@pytest.mark.parametrize(
    "robot_name", ["paper_2dof", "ur5", "panda", "double_pendulum_continuous"]
)
@pytest.mark.parametrize("name", LAWS)
def test_the_engine_torque_is_the_numpy_law(robot_name, name):
    robot = ftc.load_robot(robot_name)
    robot.damping = np.full(robot.nv, 0.3)
    robot.coulomb_friction = np.full(robot.nv, 0.2)
    ctrl = controller(name, robot)
    assert engine.single_state(ctrl)[1] is not None
    for seed in range(3):
        x = state(robot, seed)
        z = np.full((1, robot.nv), 0.01 * seed)  # the PID law's integral
        reference = ctrl.batch_torques(*(a[None] for a in x), z)[0]
        got = ctrl.torque(*x, state=z)
        # Same operations in the same order (see test_agreement.py).
        np.testing.assert_allclose(
            got,
            reference,
            rtol=0,
            atol=1e-12 * max(1.0, np.abs(reference).max()),
        )


def test_inputs_the_engine_does_not_take_go_the_checked_path():
    robot = ftc.load_robot("ur5")
    ctrl = controller("fidc", robot)
    q, v, q_d, v_d, a_d = state(robot, 0)
    expected = ctrl.batch_torques(
        q[None], v[None], q_d[None], v_d[None], a_d[None]
    )[0]
    # Lists, float32 and non-contiguous views are converted, not refused.
    np.testing.assert_allclose(
        ctrl.torque(q.tolist(), v, q_d, v_d, a_d), expected, rtol=1e-14
    )
    np.testing.assert_allclose(
        ctrl.torque(q, v.astype(np.float32), q_d, v_d, a_d),
        ctrl.torque(q, v.astype(np.float32).astype(float), q_d, v_d, a_d),
        rtol=1e-14,
    )
    wide = np.stack([q, q], axis=1)[:, 0]  # a strided view
    np.testing.assert_allclose(
        ctrl.torque(wide, v, q_d, v_d, a_d), expected, rtol=1e-14
    )
    with pytest.raises(ftc.ShapeError, match=r"q has shape \(5,\)"):
        ctrl.torque(q[:5], v, q_d, v_d, a_d)
    with pytest.raises(ftc.ShapeError, match="a_d"):
        ctrl.torque(q, v, q_d, v_d, np.zeros(7))


def test_a_changed_robot_is_seen():
    """The engine's copy of the damping follows the robot's."""
    robot = ftc.load_robot("ur5")
    ctrl = controller("idc", robot)
    x = state(robot, 1)
    before = ctrl.torque(*x)
    robot.damping = np.full(robot.nv, 2.0)  # [N m s/rad]
    after = ctrl.torque(*x)
    np.testing.assert_allclose(after - before, 2.0 * x[1], rtol=1e-12)


def test_ftc_engine_numpy_keeps_torque_on_numpy(monkeypatch):
    monkeypatch.setenv("FTC_ENGINE", "numpy")
    robot = ftc.load_robot("ur5")
    ctrl = controller("fidc", robot)
    assert engine.single_state(ctrl)[1] is None
    x = state(robot, 2)
    np.testing.assert_array_equal(
        ctrl.torque(*x), ctrl.batch_torques(*(a[None] for a in x))[0]
    )


def test_controllers_with_an_engine_twin_still_pickle_and_stack():
    import pickle

    robot = ftc.load_robot("ur5")
    a = ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)
    b = ftc.FIDC(robot, Kp=80.0, Kd=25.0, a1=0.5)
    x = state(robot, 3)
    a.torque(*x)  # builds a's engine twin
    copy = pickle.loads(pickle.dumps(a))
    np.testing.assert_array_equal(copy.torque(*x), a.torque(*x))
    stacked = ftc.FIDC.stack([a, b])
    np.testing.assert_array_equal(stacked.Kp[:, 0], [50.0, 80.0])
    # Each member's row is that member's law, not a's twin with a's gains.
    rows = stacked.batch_torques(*(np.stack([v, v]) for v in x))
    np.testing.assert_allclose(rows[1], b.torque(*x), rtol=1e-12)
