"""simulate_batch(): each member is the single simulate() of its inputs.

simulate() is the batch of one: both run the same loop, laws and
integrator on (N, ·) arrays, and Pinocchio's batched RNEA/ABA run the same
C++ as the single calls (ABA in the world convention on both paths), so
the two should agree to rounding; the assertions allow 1e-12 (absolute on
states of order 1, relative on torques), the bound the batch promises.
Over seconds of a finite-time law a difference in the last bit grows by
orders of magnitude (Sig amplifies round-off near zero error), so these
comparisons fail loudly if an operation is reordered, not only if the
maths is wrong.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.simulate import usable_cores
from finite_time_ctrl.trajectories import PaperTrajectory

DT = 1e-3  # [s]


def _assert_same(batch, single):
    assert len(batch) == len(single)
    assert batch.success == single.success
    for name in ("t", "q", "v", "tau", "q_d", "v_d", "a_d", "e", "de"):
        b, s = getattr(batch, name), getattr(single, name)
        assert b.shape == s.shape, name
        scale = max(1.0, float(np.max(np.abs(s)))) if s.size else 1.0
        np.testing.assert_allclose(
            b, s, rtol=0, atol=1e-12 * scale, err_msg=name
        )
    if single.saturated is None:
        assert batch.saturated is None
    else:
        np.testing.assert_array_equal(batch.saturated, single.saturated)


def _paper_controllers(robot):
    return {
        "FIDC": ftc.FIDC(robot, Kp=[50, 40], Kd=[25, 20], a1=0.5),
        "IDC": ftc.IDC(robot, Kp=[50, 40], Kd=[25, 20]),
        "CTSM": ftc.CTSM(robot, beta=0.5, gamma=1.5, k1=25, k2=20, r=0.2),
        "CFPD+": ftc.CFPDPlus(robot, Kp=[50, 40], Kd=[25, 20], a1=0.5),
    }


@pytest.fixture
def arm6():
    """A 6-DOF revolute arm with damping: the abaInParallel path."""
    return ftc.Robot(
        pin.buildSampleModelManipulator(), damping=np.linspace(0.5, 0.1, 6)
    )


def _traj6(scale=1.0):
    return PaperTrajectory(
        amplitude=scale * np.linspace(1.0, 0.5, 6),
        frequency=np.linspace(1.0, 2.5, 6),
    )


@pytest.mark.parametrize("name", ["FIDC", "IDC", "CTSM", "CFPD+"])
def test_paper_arm_members_equal_single_rollouts(paper_arm, rng, name):
    """Mimic plant (member-by-member solve), 1 s of each paper law."""
    ctrl = _paper_controllers(paper_arm)[name]
    q0 = np.array([2.0, -1.0]) + 0.3 * rng.standard_normal((3, 2))
    v0 = 0.5 * rng.standard_normal((3, 2))
    traj = PaperTrajectory()
    batch = ftc.simulate_batch(
        paper_arm, ctrl, traj, q0, v0, t_final=1.0, dt=DT
    )
    assert len(batch) == 3
    for i in range(3):
        single = ftc.simulate(
            paper_arm, ctrl, traj, q0[i], v0[i], t_final=1.0, dt=DT
        )
        _assert_same(batch[i], single)


@pytest.mark.parametrize("n_threads", [1, 2, 3])
@pytest.mark.parametrize("name", ["FIDC", "IDC", "CTSM", "CFPD+"])
def test_different_gains_and_references_per_member(arm6, rng, name, n_threads):
    """abaInParallel plant; gains and references differ between members."""
    n = 5
    kp = [np.linspace(50, 40, 6) * (1 + 0.2 * i) for i in range(n)]
    kd = [np.linspace(25, 20, 6) * (1 + 0.1 * i) for i in range(n)]
    make = {
        "FIDC": lambda i: ftc.FIDC(arm6, Kp=kp[i], Kd=kd[i], a1=0.5),
        "IDC": lambda i: ftc.IDC(arm6, Kp=kp[i], Kd=kd[i]),
        "CTSM": lambda i: ftc.CTSM(
            arm6,
            beta=0.4 + 0.05 * i,
            gamma=1.5,
            k1=20.0 + i,
            k2=15.0 + i,
            r=0.2,
        ),
        "CFPD+": lambda i: ftc.CFPDPlus(arm6, Kp=kp[i], Kd=kd[i], a1=0.5),
    }[name]
    ctrls = [make(i) for i in range(n)]
    trajs = [_traj6(1.0 - 0.1 * i) for i in range(n)]
    q0 = np.linspace(0.4, -0.3, 6) + 0.2 * rng.standard_normal((n, 6))
    batch = ftc.simulate_batch(
        arm6,
        ctrls,
        trajs,
        q0,
        t_final=1.0,
        dt=DT,
        substeps=2,
        n_threads=n_threads,
    )
    for i in range(n):
        single = ftc.simulate(
            arm6, ctrls[i], trajs[i], q0[i], t_final=1.0, dt=DT, substeps=2
        )
        _assert_same(batch[i], single)
        assert batch[i].settings["batch"] == {
            "member": i,
            "size": n,
            "n_threads": min(n_threads, usable_cores()),
        }


def test_model_mismatch_and_mixed_exponents(arm6, rng):
    """The controller's nominal robot differs from the plant, and FIDC
    members with different a1 are stacked into one law."""
    nominal = ftc.Robot(pin.buildSampleModelManipulator())  # no damping
    ctrls = [
        ftc.FIDC(nominal, Kp=40.0, Kd=20.0, a1=a1) for a1 in (0.3, 0.5, 0.7)
    ]
    q0 = np.linspace(0.4, -0.3, 6) + 0.2 * rng.standard_normal((3, 6))
    batch = ftc.simulate_batch(arm6, ctrls, _traj6(), q0, t_final=0.5, dt=DT)
    for i in range(3):
        single = ftc.simulate(
            arm6, ctrls[i], _traj6(), q0[i], t_final=0.5, dt=DT
        )
        _assert_same(batch[i], single)


def test_lie_group_plant(rng):
    """Continuous joints (nq = 2 nv): configurations stay on the group."""
    model = pin.Model()
    parent = 0
    for i in range(2):
        parent = model.addJoint(
            parent,
            pin.JointModelRUBY(),
            pin.SE3(np.eye(3), np.array([0.0, 0.0, -0.5 * i])),
            f"j{i}",
        )
        model.appendBodyToJoint(
            parent,
            pin.Inertia(
                2.0, np.array([0.0, 0.0, -0.25]), np.diag([0.2, 0.2, 0.05])
            ),
            pin.SE3.Identity(),
        )
    robot = ftc.Robot(model)
    ctrl = ftc.IDC(robot, Kp=30.0, Kd=10.0)
    th = rng.uniform(-1, 1, (4, 2))
    q0 = np.stack(
        [
            np.cos(th[:, 0]),
            np.sin(th[:, 0]),
            np.cos(th[:, 1]),
            np.sin(th[:, 1]),
        ],
        axis=1,
    )

    class Hold(ftc.trajectories.Trajectory):
        nq, nv = 4, 2

        def evaluate(self, t):
            q = np.tile([1.0, 0.0, 1.0, 0.0], (len(t), 1))
            return q, np.zeros((len(t), 2)), np.zeros((len(t), 2))

    batch = ftc.simulate_batch(robot, ctrl, Hold(), q0, t_final=0.5, dt=DT)
    for i in range(4):
        single = ftc.simulate(robot, ctrl, Hold(), q0[i], t_final=0.5, dt=DT)
        _assert_same(batch[i], single)
        # Unit (cos, sin) pairs: the Lie-group integration was used.
        c, s = batch[i].q[:, 0::2], batch[i].q[:, 1::2]
        np.testing.assert_allclose(c**2 + s**2, 1.0, rtol=0, atol=1e-12)


def test_batch_of_one_equals_simulate(arm6):
    """N = 1: Pinocchio's batched calls return 1-D arrays for one column;
    the batch must still give a (N, nv) result and the single rollout."""
    ctrl = ftc.FIDC(arm6, Kp=50.0, Kd=25.0, a1=0.5)
    q0 = np.linspace(0.4, -0.3, 6)
    (ro,) = ftc.simulate_batch(
        arm6, ctrl, _traj6(), q0[None, :], t_final=0.3, dt=DT
    )
    _assert_same(
        ro, ftc.simulate(arm6, ctrl, _traj6(), q0, t_final=0.3, dt=DT)
    )


@pytest.mark.parametrize("plant_name", ["paper", "arm6"])
def test_a_diverging_member_stops_and_the_others_run_on(
    paper_arm, arm6, plant_name
):
    plant = paper_arm if plant_name == "paper" else arm6
    n = plant.nv
    traj = PaperTrajectory() if n == 2 else _traj6()
    q0 = np.tile(np.linspace(0.4, -0.3, n), (3, 1))
    # Kp dt^2 >> 4: the sampled loop is violently unstable.
    ctrls = [
        ftc.IDC(plant, Kp=50.0, Kd=20.0),
        ftc.IDC(plant, Kp=1e9, Kd=1e5),
        ftc.IDC(plant, Kp=40.0, Kd=15.0),
    ]
    batch = ftc.simulate_batch(
        plant, ctrls, traj, q0, t_final=1.0, dt=DT, throw=False
    )
    assert [ro.success for ro in batch] == [True, False, True]
    for i in range(3):
        single = ftc.simulate(
            plant, ctrls[i], traj, q0[i], t_final=1.0, dt=DT, throw=False
        )
        _assert_same(batch[i], single)
    assert len(batch[1]) < 1001 and batch[1].status == -1
    assert batch[1].message.startswith("member 1: ")
    single1 = ftc.simulate(
        plant, ctrls[1], traj, q0[1], t_final=1.0, dt=DT, throw=False
    )
    assert batch[1].message == "member 1: " + single1.message

    with pytest.raises(
        ftc.SimulationError, match="1 of 3 members failed; member 1: "
    ) as info:
        ftc.simulate_batch(plant, ctrls, traj, q0, t_final=1.0, dt=DT)
    assert [ro.success for ro in info.value.rollout] == [True, False, True]


# ----------------------------------------------------------------------
# Bad input
@pytest.fixture
def fidc(paper_arm):
    return _paper_controllers(paper_arm)["FIDC"]


def test_empty_batch_is_refused(paper_arm, fidc):
    with pytest.raises(
        ftc.ShapeError, match=r"at least one member \(N >= 1\)"
    ):
        ftc.simulate_batch(
            paper_arm,
            fidc,
            PaperTrajectory(),
            np.empty((0, 2)),
            t_final=0.1,
            dt=DT,
        )


@pytest.mark.parametrize(
    "q0, match",
    [
        ([2.0, -1.0], r"shape \(2,\).*\(N, 2\).*q0\[None, :\]"),
        (np.zeros((3, 3)), r"shape \(3, 3\).*nq=2.*\(N, 2\)"),
        (np.zeros((3, 2, 1)), r"shape \(3, 2, 1\)"),
    ],
)
def test_q0_must_be_n_by_nq(paper_arm, fidc, q0, match):
    with pytest.raises(ftc.ShapeError, match=match):
        ftc.simulate_batch(
            paper_arm, fidc, PaperTrajectory(), q0, t_final=0.1, dt=DT
        )


def test_v0_rows_must_match_q0(paper_arm, fidc):
    with pytest.raises(ftc.ShapeError, match="v0 has 2 rows but q0 has 3"):
        ftc.simulate_batch(
            paper_arm,
            fidc,
            PaperTrajectory(),
            np.zeros((3, 2)),
            np.zeros((2, 2)),
            t_final=0.1,
            dt=DT,
        )
    with pytest.raises(ftc.ShapeError, match=r"v0 has shape \(3, 5\)"):
        ftc.simulate_batch(
            paper_arm,
            fidc,
            PaperTrajectory(),
            np.zeros((3, 2)),
            np.zeros((3, 5)),
            t_final=0.1,
            dt=DT,
        )


def test_sequences_must_have_one_entry_per_member(paper_arm, fidc):
    q0 = np.zeros((3, 2))
    with pytest.raises(ftc.ShapeError, match="2 controllers for 3 members"):
        ftc.simulate_batch(
            paper_arm, [fidc, fidc], PaperTrajectory(), q0, t_final=0.1, dt=DT
        )
    with pytest.raises(ftc.ShapeError, match="4 trajectories for 3 members"):
        ftc.simulate_batch(
            paper_arm, fidc, [PaperTrajectory()] * 4, q0, t_final=0.1, dt=DT
        )
    with pytest.raises(
        TypeError,
        match=r"controller\[1\]: controller must be a "
        "finite_time_ctrl Controller or Pipeline; got str",
    ):
        ftc.simulate_batch(
            paper_arm,
            [fidc, "FIDC", fidc],
            PaperTrajectory(),
            q0,
            t_final=0.1,
            dt=DT,
        )


def test_sizes_and_settings_are_checked_like_simulate(paper_arm, fidc, arm6):
    q0 = np.zeros((2, 2))
    with pytest.raises(
        ftc.ShapeError, match="the controller's robot has nq=6"
    ):
        ftc.simulate_batch(
            paper_arm,
            ftc.IDC(arm6, Kp=1.0, Kd=1.0),
            PaperTrajectory(),
            q0,
            t_final=0.1,
            dt=DT,
        )
    with pytest.raises(ftc.ShapeError, match="the trajectory has nq=6"):
        ftc.simulate_batch(
            paper_arm,
            fidc,
            [PaperTrajectory(), _traj6()],
            q0,
            t_final=0.1,
            dt=DT,
        )
    with pytest.raises(ValueError, match="integer multiple of dt"):
        ftc.simulate_batch(
            paper_arm, fidc, PaperTrajectory(), q0, t_final=0.1005, dt=DT
        )
    with pytest.raises(TypeError, match="plant must be a finite_time_ctrl"):
        ftc.simulate_batch(
            paper_arm.model, fidc, PaperTrajectory(), q0, t_final=0.1, dt=DT
        )


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_n_threads_must_be_a_positive_integer(paper_arm, fidc, bad):
    with pytest.raises(
        ValueError,
        match=r"n_threads must be an integer >= 1 or None; got n_threads=",
    ):
        ftc.simulate_batch(
            paper_arm,
            fidc,
            PaperTrajectory(),
            np.zeros((2, 2)),
            t_final=0.1,
            dt=DT,
            n_threads=bad,
        )


def test_threads_are_capped_at_the_members_and_the_cores(paper_arm, fidc):
    """A thread count above the members or the cores runs on fewer."""
    batch = ftc.simulate_batch(
        paper_arm,
        fidc,
        PaperTrajectory(),
        np.zeros((2, 2)),
        t_final=0.01,
        dt=DT,
        n_threads=10_000,
    )
    used = batch[0].settings["batch"]["n_threads"]
    assert used == min(2, usable_cores())


def test_saturation_and_limit_checks_as_in_simulate(tmp_path, rng):
    """saturate=True clips every member as simulate does, mask included;
    check_limits is applied to the references."""
    from finite_time_ctrl.exceptions import TrajectoryError
    from finite_time_ctrl.trajectories import Quintic, Sinusoid

    from ._urdf import arm_urdf, write

    weak = ftc.load_robot(write(tmp_path, arm_urdf(effort="5")))
    traj = Sinusoid(weak, 0.5, 3.0)
    ctrls = [
        ftc.FIDC(weak, Kp=50.0 * (1 + i), Kd=25.0, a1=0.5) for i in range(3)
    ]
    q0 = np.array([0.6, -0.6]) + 0.1 * rng.standard_normal((3, 2))
    batch = ftc.simulate_batch(
        weak, ctrls, traj, q0, t_final=1.0, dt=DT, saturate=True
    )
    for i in range(3):
        single = ftc.simulate(
            weak, ctrls[i], traj, q0[i], t_final=1.0, dt=DT, saturate=True
        )
        _assert_same(batch[i], single)
        assert batch[i].settings["saturate"] is True
    # Not vacuous: the limit was reached, and the torque never exceeded it.
    assert all(ro.saturated.any() for ro in batch)
    assert max(np.abs(ro.tau).max() for ro in batch) <= 5.0
    unclipped = ftc.simulate_batch(weak, ctrls, traj, q0, t_final=1.0, dt=DT)
    assert unclipped[0].saturated is None
    assert np.abs(unclipped[0].tau).max() > 5.0

    far = Quintic(weak, [0.0, 0.0], offset=[3.5, 0.0], duration=1.0)
    with pytest.raises(TrajectoryError, match="position limits"):
        ftc.simulate_batch(
            weak,
            ctrls[0],
            [traj, far, traj],
            q0,
            t_final=1.0,
            dt=DT,
            check_limits="error",
        )
