"""MuJoCoPlant: the same URDF in another engine."""

from __future__ import annotations

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.exceptions import ModelError, SettingError
from finite_time_ctrl.plants import MuJoCoPlant, PinocchioPlant, Plant
from finite_time_ctrl.trajectories import Sinusoid

pytest.importorskip("mujoco")

DT = 1e-3  # [s]
T_FINAL = 2.0  # [s]


@pytest.fixture(scope="module")
def panda():
    # The fingers are mimic joints, which MuJoCo's URDF import ignores;
    # locked, the arm has the 7 joints both engines map one to one.
    return ftc.load_robot("panda", locked_joints=["panda_finger_joint1"])


def _rollout(plant, robot):
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    traj = Sinusoid(robot, 0.3, 2.0, center=0.5 * (lo + hi))
    q0 = robot.integrate(traj(0.0).q, np.full(robot.nv, 0.1))
    fidc = ftc.FIDC(robot, **ftc.FIDC.default_gains)
    return ftc.simulate(plant, fidc, traj, q0, t_final=T_FINAL, dt=DT)


def test_mujoco_plant_fits_the_plant_protocol(panda):
    plant = MuJoCoPlant(panda)
    assert isinstance(plant, Plant)
    assert (plant.nq, plant.nv) == (7, 7)


def test_mujoco_rk4_agrees_with_pinocchio_rk4_on_a_panda(panda):
    """Same ODE, same RK4 tableau, same step: only round-off differs.

    Both plants take one RK4 step of h = 1 ms per period (the Panda's
    damping, 0.003 N m s/rad, needs no more). The two engines compute the
    acceleration by different algorithms (ABA against MuJoCo's composite
    rigid body and factorisation, and MuJoCo stores each inertia in
    principal axes), so each evaluation differs by ~kappa(M) eps |a| with
    kappa(M) <= 1e3 on the Panda, eps = 2.2e-16, |a| ~ 10 rad/s^2: about
    2e-12 rad/s^2, i.e. 2e-15 rad/s per step. The closed loop contracts
    errors, so they add up at most linearly over K = 2000 steps: ~1e-11
    rad. 1e-9 leaves a factor 100 for the constants (observed: 3e-11).
    """
    mj = _rollout(MuJoCoPlant(panda, integrator="rk4"), panda)
    pin_plant = PinocchioPlant(panda)
    assert pin_plant.substeps(DT) == 1
    ref = _rollout(pin_plant, panda)
    assert mj.success and ref.success
    np.testing.assert_allclose(mj.q, ref.q, rtol=0, atol=1e-9)


def test_fidc_tracks_on_mujocos_default_integrator(panda):
    # MuJoCo's default integrator (Euler, implicit in the damping) at the
    # control period: a different discretisation, not a different model,
    # so the feedback holds the error to the sampling floor.
    rollout = _rollout(MuJoCoPlant(panda, integrator="euler"), panda)
    assert rollout.success
    assert np.abs(rollout.e[-1]).max() < 1e-4


def test_mujoco_plant_refuses_what_it_cannot_map(panda):
    with pytest.raises(ModelError, match="mimic"):
        MuJoCoPlant(ftc.load_robot("panda"))
    with pytest.raises(SettingError, match="integrator must be one of"):
        MuJoCoPlant(panda, integrator="rk45")
    with pytest.raises(SettingError, match=r"\[1, 10000\]"):
        MuJoCoPlant(panda, substeps=0)


def test_cli_track_on_the_mujoco_plant(tmp_path, capsys):
    argv = ["track", "panda", "--lock", "panda_finger_joint1"]
    out = str(tmp_path / "o")
    opts = ["--plant", "mujoco", "--t-final", "0.5", "--no-figures"]
    assert main([*argv, *opts, "--out", out]) == 0
    assert "final max |e|" in capsys.readouterr().out
    # Without the lock the mimic fingers are refused, without a traceback.
    assert main(["track", "panda", *opts, "--out", out]) == 2
    assert "mimic" in capsys.readouterr().err


def _mujoco_mass_matrix(plant, q):
    import mujoco

    m, d = plant.model, plant.data
    d.qpos[:] = 0.0
    d.qpos[plant._qadr] = q
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    return full[np.ix_(plant._vadr, plant._vadr)]


@pytest.mark.parametrize(
    "change",
    [
        {"mass_scale": 1.5},
        {"payload": (1.0, "panda_hand_tcp")},
    ],
)
def test_mujoco_plant_simulates_the_robot_it_is_given(panda, change, rng):
    """The defect: MuJoCoPlant compiled robot.urdf_path, so a perturbed
    robot (mismatch.perturbed keeps the nominal file) was simulated
    nominal: IDC's max |e| was 6.7e-3 (nominal) where PinocchioPlant gave
    0.26. Now its M(q) is the perturbed robot's: both engines compute one
    inertia from the same bodies, to round-off (kappa(M) eps |M| ~ 1e-12).
    """
    from finite_time_ctrl.mismatch import perturbed

    heavy = perturbed(panda, **change)
    plant = MuJoCoPlant(heavy, integrator="rk4")
    for q in rng.uniform(-1.0, 1.0, (5, 7)):
        np.testing.assert_allclose(
            _mujoco_mass_matrix(plant, q),
            heavy.mass_matrix(q),
            rtol=0,
            atol=1e-10,
        )
    # The nominal M(q) is far from it: the change is visible.
    q = np.full(7, 0.2)
    assert np.abs(heavy.mass_matrix(q) - panda.mass_matrix(q)).max() > 1e-2
    # IDC on the nominal model meets the mismatch on both plants alike.
    lo, hi = panda.lower_position_limit, panda.upper_position_limit
    traj = Sinusoid(panda, 0.3, 2.0, center=0.5 * (lo + hi))
    idc = ftc.IDC(panda, Kp=50.0, Kd=25.0)
    q0 = traj(0.0).q
    mj = ftc.simulate(plant, idc, traj, q0, t_final=1.0, dt=DT)
    ref = ftc.simulate(heavy, idc, traj, q0, t_final=1.0, dt=DT)
    np.testing.assert_allclose(mj.q, ref.q, rtol=0, atol=1e-8)
    assert mj.settings["plant"]["class"].endswith("MuJoCoPlant")


def test_mujoco_plant_refuses_kinematics_that_differ_from_its_file(panda):

    model = panda.model.copy()
    model.jointPlacements[3].translation[2] += 0.05
    moved = ftc.Robot(model, name="moved", urdf_path=panda.urdf_path)
    with pytest.raises(ModelError, match="is not where that file puts it"):
        MuJoCoPlant(moved)
