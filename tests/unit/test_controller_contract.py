"""The controller contract: batch-first laws, immutability, explicit state.

A law written once on batches runs in simulate, simulate_batch and
``ftc track --controller``; a controller is a read-only description that
pickles and is shared by batch members.
"""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.paper import Q0, paper_controllers
from finite_time_ctrl.trajectories import PaperTrajectory


@pytest.mark.parametrize("name", ["FIDC", "IDC", "CTSM", "CFPD+"])
def test_torques_of_a_batch_are_each_members_torque(paper_arm, rng, name):
    ctrl = paper_controllers(paper_arm)[name]
    Q, QD = rng.uniform(-2, 2, (2, 6, 2))
    V, VD, AD = rng.uniform(-2, 2, (3, 6, 2))
    batch = ctrl.batch_torques(Q, V, QD, VD, AD)
    assert batch.shape == (6, 2)
    for i in range(6):
        one = ctrl.torque(Q[i], V[i], QD[i], VD[i], AD[i])
        # rneaInParallel and rnea run the same C++: equal to rounding.
        np.testing.assert_allclose(batch[i], one, rtol=1e-14, atol=1e-12)


def test_gains_are_read_only(paper_arm):
    fidc = paper_controllers(paper_arm)["FIDC"]
    with pytest.raises(AttributeError, match="FIDC is immutable: a1"):
        fidc.a1 = 0.7
    with pytest.raises(ValueError, match="read-only"):
        fidc.Kp[0] = 1.0
    with pytest.raises(AttributeError, match="immutable"):
        del fidc.Kd
    assert fidc.a1 == 0.5 and "a1=0.5" in repr(fidc)


def test_the_gains_given_are_copied_not_frozen_in_place(paper_arm):
    Kp = np.array([50.0, 40.0])
    ftc.FIDC(paper_arm, Kp=Kp, Kd=20.0, a1=0.5)
    Kp[0] = 1.0  # the caller's array is still theirs


def test_a_controller_pickles_and_is_reused_across_rollouts(paper_arm):
    ctrl = paper_controllers(paper_arm)["FIDC"]
    again = pickle.loads(pickle.dumps(ctrl))
    assert repr(again) == repr(ctrl)
    a, b = (
        ftc.simulate(paper_arm, c, PaperTrajectory(), Q0, t_final=0.3, dt=1e-3)
        for c in (ctrl, ctrl)
    )
    np.testing.assert_array_equal(a.tau, b.tau)
    c = ftc.simulate(
        again.robot, again, PaperTrajectory(), Q0, t_final=0.3, dt=1e-3
    )
    np.testing.assert_array_equal(a.tau, c.tau)


def test_stacking_gains_computes_each_members_law(paper_arm, rng):
    members = [
        ftc.FIDC(paper_arm, Kp=[50 + i, 40], Kd=25.0, a1=a1)
        for i, a1 in enumerate((0.3, 0.5, 0.8))
    ]
    stacked = ftc.FIDC.stack(members)
    assert stacked.a1.shape == (3, 1) and stacked.Kp.shape == (3, 2)
    Q, QD = rng.uniform(-2, 2, (2, 3, 2))
    V, VD, AD = rng.uniform(-2, 2, (3, 3, 2))
    tau = stacked.batch_torques(Q, V, QD, VD, AD)
    for i, c in enumerate(members):
        np.testing.assert_allclose(
            tau[i], c.torque(Q[i], V[i], QD[i], VD[i], AD[i]), rtol=1e-14
        )
    # A gain all members share stays as it is.
    assert stacked.Kd.shape == (2,)


class Saturated(ftc.InverseDynamicsController):
    r"""A law defined by a user: PD in the acceleration, saturated by tanh.

    u = a_d - amax tanh((Kp e + Kd de) / amax): one method, nothing else.
    """

    gain_names = ("Kp", "Kd", "amax")
    cli_name = "tanh_pd"
    default_gains = {"Kp": 50.0, "Kd": 25.0, "amax": 200.0}
    gain_help = "Kp=50 Kd=25 amax=200 (a test's law)"

    def __init__(self, robot, *, Kp, Kd, amax):
        super().__init__(robot)
        self.Kp, self.Kd, self.amax = float(Kp), float(Kd), float(amax)

    def acceleration(self, e, de, a_d):
        return a_d - self.amax * np.tanh(
            (self.Kp * e + self.Kd * de) / self.amax
        )


def test_a_new_law_is_one_method_and_runs_everywhere(paper_arm, tmp_path):
    law = Saturated(paper_arm, Kp=50.0, Kd=25.0, amax=200.0)
    traj = PaperTrajectory()
    single = ftc.simulate(paper_arm, law, traj, Q0, t_final=1.0, dt=1e-3)
    # Its own equation, checked at a sample against the closed form.
    k = 100
    e, de = single.e[k], single.de[k]
    u = single.a_d[k] - 200.0 * np.tanh((50.0 * e + 25.0 * de) / 200.0)
    np.testing.assert_allclose(
        single.tau[k],
        paper_arm.inverse_dynamics(single.q[k], single.v[k], u),
        rtol=1e-13,
    )
    q0 = np.array(Q0) + np.array([[0.0, 0.0], [0.1, -0.1]])
    batch = ftc.simulate_batch(paper_arm, law, traj, q0, t_final=1.0, dt=1e-3)
    np.testing.assert_allclose(batch[0].q, single.q, rtol=0, atol=1e-12)
    # ... and in ftc track, registered by its cli_name alone.
    out = tmp_path / "tanh"
    status = main(
        [
            "track",
            "paper_2dof",
            "--controller",
            "tanh_pd",
            "--gain",
            "amax=150",
            "--t-final",
            "0.5",
            "--out",
            str(out),
            "--no-figures",
        ]
    )
    assert status == 0
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["controllers"]["Saturated"]["gains"]["amax"] == 150.0


def test_overriding_acceleration_changes_both_loops(paper_arm):
    """A subclass of FIDC that doubles its feedback is what runs."""

    class Doubled(ftc.FIDC):
        def acceleration(self, e, de, a_d):
            return a_d + 2.0 * (super().acceleration(e, de, a_d) - a_d)

    base = paper_controllers(paper_arm)["FIDC"]
    doubled = Doubled(paper_arm, Kp=base.Kp, Kd=base.Kd, a1=base.a1)
    traj = PaperTrajectory()
    for run in (
        lambda c: ftc.simulate(paper_arm, c, traj, Q0, t_final=0.05, dt=1e-3),
        lambda c: ftc.simulate_batch(
            paper_arm, c, traj, np.array([Q0]), t_final=0.05, dt=1e-3
        )[0],
    ):
        a, b = run(base), run(doubled)
        fb_a = a.tau[0] - paper_arm.inverse_dynamics(a.q[0], a.v[0], a.a_d[0])
        fb_b = b.tau[0] - paper_arm.inverse_dynamics(b.q[0], b.v[0], b.a_d[0])
        np.testing.assert_allclose(fb_b, 2.0 * fb_a, rtol=1e-12)
