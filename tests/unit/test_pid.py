"""PID: the stateful law, on physics (an unmodelled payload) and contract."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.trajectories import Quintic

# Triple pole at -5 [1/s]: (s + 5)^3 = s^3 + 15 s^2 + 75 s + 125, so the
# PID's error dynamics decays like t^2 e^{-5t} and IDC's (Kd = 15,
# Kp = 75: poles -7.5 +- 4.3i) like e^{-7.5t}.
KP, KD, KI = 75.0, 15.0, 125.0  # [1/s^2], [1/s], [1/s^3]
T_FINAL = 12.0  # [s]
DT = 1e-3  # [s]


def _payload_plant(paper_arm, mass=1.5):
    """The paper's arm with a point mass at the tip of link 2 [kg]."""
    model = pin.Model(paper_arm.model)
    joint = model.getJointId("joint2")
    tip = pin.SE3(np.eye(3), np.array([0.45, 0.0, 0.0]))
    model.appendBodyToJoint(joint, pin.Inertia.FromSphere(mass, 0.01), tip)
    return ftc.Robot(model, name="paper_2dof + payload")


def _hold(paper_arm):
    """Move from (0.3, -0.2) to (0.8, 0.4) in 1 s, then hold."""
    start = np.array([0.3, -0.2])
    return start, Quintic(paper_arm, start, np.array([0.8, 0.4]), duration=1.0)


def test_idc_keeps_the_payload_offset_and_pid_removes_it(paper_arm):
    plant = _payload_plant(paper_arm)
    q0, traj = _hold(paper_arm)
    idc = ftc.IDC(paper_arm, Kp=KP, Kd=KD)
    pid = ftc.PID(paper_arm, Kp=KP, Ki=KI, Kd=KD)
    ro_idc, ro_pid = (
        ftc.simulate(plant, c, traj, q0, t_final=T_FINAL, dt=DT)
        for c in (idc, pid)
    )
    # IDC at rest: g_p(q) = tau = M_n(q)(-Kp e) + g_n(q), hence
    # e = -(Kp M_n)^-1 (g_p - g_n) exactly; 11 s after the move its
    # transient (e^{-7.5 t} nominally, slower with the payload's inertia)
    # is far below the 1e-6 asked.
    q = ro_idc.q[-1]
    predicted = -np.linalg.solve(
        KP * paper_arm.mass_matrix(q), plant.gravity(q) - paper_arm.gravity(q)
    )
    np.testing.assert_allclose(ro_idc.e[-1], predicted, rtol=1e-6)
    assert np.abs(ro_idc.e[-1]).max() > 1e-2  # a real offset
    # PID: the payload also raises link 2's inertia (0.62 -> 0.92 kg m^2),
    # which slows the nominal t^2 e^{-5t}; from an error of 2e-2 when the
    # hold starts, the bound 1e-9 eleven seconds later asks for a decay
    # rate above 1.5 1/s, while IDC's offset of 1e-2 does not decay.
    assert np.abs(ro_pid.e[-1]).max() < 1e-9
    assert np.abs(ro_pid.e[-1]).max() < 1e-6 * np.abs(ro_idc.e[-1]).max()


def test_pid_state_is_explicit_and_per_rollout(paper_arm, rng):
    pid = ftc.PID(paper_arm, Kp=KP, Ki=KI, Kd=KD)
    z = pid.init_state(3)
    np.testing.assert_array_equal(z, np.zeros((3, 2)))
    Q, QD = rng.uniform(-1, 1, (2, 3, 2))
    V, VD, AD = rng.uniform(-1, 1, (3, 3, 2))
    z1 = pid.update_state(z, Q, V, QD, VD, AD, dt=0.01)
    np.testing.assert_array_equal(z, np.zeros((3, 2)))  # not changed
    np.testing.assert_allclose(z1, 0.01 * (Q - QD), rtol=1e-15)
    # The integral enters the commanded acceleration as -Ki z.
    idc = ftc.IDC(paper_arm, Kp=KP, Kd=KD)
    diff = pid.batch_torques(Q, V, QD, VD, AD, z1) - idc.batch_torques(
        Q, V, QD, VD, AD
    )
    for i in range(3):
        np.testing.assert_allclose(
            diff[i],
            paper_arm.mass_matrix(Q[i]) @ (-KI * z1[i]),
            rtol=1e-10,
            atol=1e-12,
        )
    # Two rollouts of one controller start from a zero integral each.
    q0, traj = _hold(paper_arm)
    a, b = (
        ftc.simulate(paper_arm, pid, traj, q0, t_final=0.2, dt=DT)
        for _ in range(2)
    )
    np.testing.assert_array_equal(a.tau, b.tau)


def test_pid_batch_members_equal_single_rollouts(paper_arm):
    plant = _payload_plant(paper_arm)
    q0, traj = _hold(paper_arm)
    pids = [ftc.PID(paper_arm, Kp=KP, Ki=ki, Kd=KD) for ki in (50.0, KI)]
    batch = ftc.simulate_batch(
        plant, pids, traj, np.tile(q0, (2, 1)), t_final=1.0, dt=DT
    )
    for c, ro in zip(pids, batch):
        one = ftc.simulate(plant, c, traj, q0, t_final=1.0, dt=DT)
        np.testing.assert_allclose(ro.q, one.q, rtol=0, atol=1e-12)


def test_unstable_integral_gain_is_refused(paper_arm):
    with pytest.raises(ftc.GainError, match=r"Ki must be < Kp\*Kd.*Ki\[0\]"):
        ftc.PID(paper_arm, Kp=10.0, Ki=200.0, Kd=5.0)
