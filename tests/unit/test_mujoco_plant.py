"""MuJoCoPlant: the same URDF in another engine (issue 11, item 7)."""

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
