"""SampledDampingCompensation: damping compensated for the held torque.

Observed: with URDF damping relaxing velocities at 1.5e4 1/s, a
torque computed as if continuous left FIDC at 0.28 rad on xarm7 at 1 ms.
"""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.controllers import SampledDampingCompensation
from finite_time_ctrl.trajectories import Sinusoid

T = 1e-3  # [s], the control period


def _expm(X):
    """exp(X) by scaling and squaring a degree-20 Taylor sum.

    Independent of the library's phi-functions (Moler and Van Loan,
    "Nineteen dubious ways", method 3): X / 2^s has norm below 1/2, where
    20 terms leave 0.5^21 / 21! < 1e-25, and round-off grows by the s
    squarings to about s * 1e-16 of the result.
    """
    norm = np.abs(X).sum(axis=1).max()
    s = max(0, int(np.ceil(np.log2(max(norm, 1e-300))))) + 1
    Y = X / 2.0**s
    out, term = np.eye(len(X)), np.eye(len(X))
    for k in range(1, 21):
        term = term @ Y / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


def _fidc(robot):
    return ftc.FIDC(robot, Kp=50.0, Kd=25.0, a1=0.5)


def _state(rng, nv, n=3):
    e = 0.05 * rng.standard_normal((n, nv))
    de = 0.5 * rng.standard_normal((n, nv))
    return e, de


def test_without_damping_the_torque_is_the_wrapped_laws(paper_arm, rng):
    """Damping and friction 0: lambda T = 0, the plain law exactly."""
    law = _fidc(paper_arm)
    wrapped = SampledDampingCompensation(law)
    q_d = rng.standard_normal((3, 2))
    v_d, a_d = rng.standard_normal((3, 2)), rng.standard_normal((3, 2))
    e, de = _state(rng, 2)
    args = (q_d + e, v_d + de, q_d, v_d, a_d)
    np.testing.assert_allclose(
        wrapped.batch_torques(*args, dt=T),
        law.batch_torques(*args),
        rtol=1e-12,
        atol=0,
    )


def test_the_compensation_departs_from_the_plain_law_as_lambda_t(
    paper_arm, rng
):
    """As lambda T -> 0, tau - tau_plain = M (Phi - I) u_c + ... = O(lambda T).

    Phi = I + T A / 2 + O((T A)^2), and the reference shift is
    T^2 A / 12 a_d: both linear in the damping at small lambda T. Halving
    the damping halves the departure, to the relative size of the next
    term, lambda T / 6 (below 1e-3 here).
    """
    q_d = rng.standard_normal((3, 2))
    v_d, a_d = rng.standard_normal((3, 2)), rng.standard_normal((3, 2))
    e, de = _state(rng, 2)
    args = (q_d + e, v_d + de, q_d, v_d, a_d)
    departures = []
    for d in (0.01, 0.005):
        paper_arm.damping = [d, d]
        assert paper_arm.damping_rate() * T < 6e-3
        law = _fidc(paper_arm)
        wrapped = SampledDampingCompensation(law)
        departures.append(
            np.abs(
                wrapped.batch_torques(*args, dt=T) - law.batch_torques(*args)
            ).max()
        )
    assert departures[1] > 0.0
    np.testing.assert_allclose(departures[0] / departures[1], 2.0, rtol=1e-3)


def test_one_period_of_the_model_gives_the_commanded_velocity(paper_arm):
    """v(t_k + T) = v_k + T u_c in the compensation's model of the period.

    The model: M, C v + g frozen at the sample, dissipation linearised at
    v_k, the torque held; its exact solution is computed here by a matrix
    exponential of the augmented system, not by the library's
    phi-functions. The damping and friction (its slope at a joint near
    rest) make lambda T exceed 5, where the plain law's velocity misses
    by a factor of order lambda T. The only error is
    round-off, amplified by Phi (norm up to 1 + lambda T): 1e-9 of T u_c
    leaves four orders of magnitude.
    """
    paper_arm.damping = [300.0, 5.0]  # [N m s/rad]
    paper_arm.coulomb_friction = [1.0, 50.0]  # [N m]
    law = _fidc(paper_arm)
    wrapped = SampledDampingCompensation(law)
    q = np.array([[0.3, -0.8]])
    v = np.array([[0.4, 0.003]])  # joint 2 inside the friction band
    q_d = q - np.array([[0.02, -0.01]])
    v_d = v - np.array([[0.1, 0.05]])
    a_d = np.zeros((1, 2))  # no reference shift: u_c is the law's
    tau = wrapped.batch_torques(q, v, q_d, v_d, a_d, dt=T)[0]
    u_c = law.acceleration(q - q_d, v - v_d, a_d)[0]

    M = paper_arm.mass_matrix(q[0])
    vs = paper_arm.coulomb_velocity
    slope = paper_arm.coulomb_friction / vs / np.cosh(v[0] / vs) ** 2
    A = np.linalg.solve(M, np.diag(paper_arm.damping + slope))
    assert np.linalg.eigvals(A).real.max() * T > 5.0
    # w = v - v_k obeys dw/dt = -A w + b, b the acceleration at v_k.
    b = np.linalg.solve(
        M, tau - paper_arm.inverse_dynamics(q[0], v[0], np.zeros(2))
    )
    X = np.zeros((3, 3))
    X[:2, :2], X[:2, 2] = -T * A, T * b
    w_T = _expm(X)[:2, 2]
    np.testing.assert_allclose(w_T, T * u_c, rtol=1e-9, atol=0)
    # The plain law's torque misses by half or more on a joint.
    b_plain = np.linalg.solve(
        M,
        law.batch_torques(q, v, q_d, v_d, a_d)[0]
        - paper_arm.inverse_dynamics(q[0], v[0], np.zeros(2)),
    )
    X[:2, 2] = T * b_plain
    w_plain = _expm(X)[:2, 2]
    miss = np.abs(w_plain - T * u_c) / np.abs(T * u_c)
    assert miss.max() > 0.5


def test_only_a_computed_torque_law_is_wrapped(paper_arm):
    with pytest.raises(TypeError, match="PID, which computes its own"):
        SampledDampingCompensation(ftc.PID(paper_arm, Kp=4.0, Ki=1.0, Kd=4.0))
    with pytest.raises(TypeError, match="CFPDPlus"):
        SampledDampingCompensation(
            ftc.CFPDPlus(paper_arm, Kp=1.0, Kd=1.0, a1=0.5)
        )
    wrapped = SampledDampingCompensation(_fidc(paper_arm))
    # The period is the loop's: a torque without one is refused.
    x = np.zeros((1, 2))
    with pytest.raises(ftc.SettingError, match="dt must be a finite number"):
        wrapped.batch_torques(x, x, x, x, x)
    assert repr(wrapped).startswith(
        "SampledDampingCompensation(robot='paper_2dof', inner=FIDC("
    )
    assert wrapped.label == "FIDC"


def _z1_rollout(damping_scale=1.0, compensate=True, t_final=2.0):
    """FIDC on z1 as ftc track runs it: default gains, sinusoid, 1 ms."""
    plant = ftc.load_robot("z1")
    nominal = ftc.load_robot("z1")
    nominal.damping = damping_scale * plant.damping
    center = 0.5 * (plant.lower_position_limit + plant.upper_position_limit)
    span = plant.upper_position_limit - plant.lower_position_limit
    traj = Sinusoid(plant, np.minimum(0.3, 0.4 * span), 2.0, center=center)
    q0 = traj(0.0).q + np.minimum(0.1, 0.25 * span)
    law = _fidc(nominal)
    if compensate:
        law = SampledDampingCompensation(law)
    return ftc.simulate(
        ftc.PinocchioPlant(plant),
        law,
        traj,
        q0,
        t_final=t_final,
        dt=T,
        throw=False,
    )


def test_z1_tracks_to_below_1e_4_at_1_ms():
    """z1's URDF damping (3.3e3 1/s) and friction (3.4e5 1/s at rest).

    Measured: 9.1e-7 rad compensated, 1.8e-3 rad with the plain law (the
    target is 1e-4). The plant is the default implicit one,
    whose final error agrees with a converged explicit rollout (173
    substeps per period) to 6e-11 rad (docs/real_robots.md).
    """
    compensated = _z1_rollout()
    plain = _z1_rollout(compensate=False)
    assert compensated.success and plain.success
    final = np.abs(compensated.e[-1]).max()
    assert final < 1e-4
    assert np.abs(plain.e[-1]).max() > 100 * final


def test_the_compensation_needs_the_damping_it_compensates():
    """5 % too much damping in the model diverges; 5 % too little costs
    five orders of magnitude (measured 0.12 rad against 9.1e-7).

    Phi grows as lambda T (3.3 on z1 from the damping alone, at its
    fastest mode), so a relative model error eps becomes an acceleration error
    eps lambda T times the commanded one, at every sample.
    """
    over = _z1_rollout(damping_scale=1.05, t_final=0.5)
    assert not over.success and "diverged" in over.message
    under = _z1_rollout(damping_scale=0.95)
    assert under.success
    assert np.abs(under.e[-1]).max() > 1e-2


def test_on_the_reference_the_model_advances_as_the_reference_does(
    paper_arm,
):
    """e_k = 0 on the shifted reference: one period of the model moves
    q by T v_d + T^2 a_d / 2, as the reference does, and v by T a_d.

    Heavy damping (lambda T up to 3.6): the joint reaches its new velocity
    early in the period, and the position would gain T^2 (beta - 1/2) a_d
    without the reference velocity's shift. beta(TA) = phi_2 phi_1^-1 is
    computed here from the exponential of the augmented matrix
    [[-TA, I, 0], [0, 0, I], [0, 0, 0]], whose first block row is
    (e^-TA, phi_1(-TA), phi_2(-TA)) (Hochbruck and Ostermann 2010),
    independently of the library. Round-off only: 1e-9 of the motion.
    """
    paper_arm.damping = [30000.0, 1000.0]  # [N m s/rad]
    law = _fidc(paper_arm)
    wrapped = SampledDampingCompensation(law)
    q = np.array([0.3, -0.8])
    v_d, a_d = np.array([0.7, -0.4]), np.array([3.0, 5.0])
    M = paper_arm.mass_matrix(q)
    A = np.linalg.solve(M, np.diag(paper_arm.damping))
    assert np.linalg.eigvals(A).real.max() * T > 3.0
    n = 2
    X = np.zeros((3 * n, 3 * n))
    X[:n, :n], X[:n, n : 2 * n] = -T * A, np.eye(n)
    X[n : 2 * n, 2 * n :] = np.eye(n)
    E = _expm(X)
    phi1, phi2 = E[:n, n : 2 * n], E[:n, 2 * n :]
    beta = phi2 @ np.linalg.inv(phi1)
    v = v_d - T * (beta @ a_d - 0.5 * a_d)  # on the shifted reference
    tau = wrapped.torque(q, v, q, v_d, a_d, dt=T)
    # The model over the period: z = (q - q_k, v - v_k, 1).
    b = np.linalg.solve(M, tau - paper_arm.inverse_dynamics(q, v, 0 * v))
    Z = np.zeros((2 * n + 1, 2 * n + 1))
    Z[:n, n : 2 * n], Z[:n, -1] = np.eye(n), v
    Z[n : 2 * n, n : 2 * n], Z[n : 2 * n, -1] = -A, b
    z = _expm(T * Z)[:, -1]
    motion = T * np.abs(v_d).max()
    np.testing.assert_allclose(
        z[:n], T * v_d + 0.5 * T**2 * a_d, rtol=0, atol=1e-9 * motion
    )
    # The velocity gains T a_d: it stays on the shifted reference.
    np.testing.assert_allclose(
        z[n : 2 * n], T * a_d, rtol=0, atol=1e-9 * motion / T
    )
