"""Rollout.settings as a typed record that still reads as today's JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.paper import Q0, paper_controllers
from finite_time_ctrl.rollout_settings import BatchInfo, RolloutSettings
from finite_time_ctrl.trajectories import PaperTrajectory
from tests.rollouts import zero_rollout

#: The keys of a simulate() rollout's settings in this release's files.
KEYS = [
    "dt",
    "t_final",
    "saturate",
    "record_every",
    "engine",
    "engine_reason",
    "dynamics",
    "robot",
    "plant",
    "plant_urdf",
    "plant_package_dirs",
    "plant_load",
    "joint_names",
    "q0",
    "v0",
    "controller",
    "controller_repr",
    "pipeline",
    "disturbance",
    "trajectory",
]


@pytest.fixture(scope="module")
def rollout():
    arm = ftc.load_robot("paper_2dof")
    ctrl = paper_controllers(arm)["FIDC"]
    return ftc.simulate(
        arm, ctrl, PaperTrajectory(), Q0, t_final=0.05, dt=1e-3
    )


def test_settings_are_typed_and_read_as_the_dict(rollout):
    s = rollout.settings
    assert isinstance(s, RolloutSettings)
    assert isinstance(s.dt, float) and s.dt == 1e-3 == s["dt"]
    assert s.controller == "FIDC" == s.get("controller")
    assert list(s) == KEYS and s.batch is None and "batch" not in s
    assert json.loads(json.dumps(dict(s))) == s.to_dict()


def test_a_batch_member_knows_where_it_sat():
    arm = ftc.load_robot("paper_2dof")
    ctrl = paper_controllers(arm)["FIDC"]
    batch = ftc.simulate_batch(
        arm,
        ctrl,
        PaperTrajectory(),
        np.tile(Q0, (2, 1)),
        t_final=0.01,
        dt=1e-3,
    )
    info = batch[1].settings.batch
    assert isinstance(info, BatchInfo) and info.member == 1 and info.size == 2
    assert batch[1].settings["batch"] == info.to_dict()


def test_save_and_load_keep_the_json_and_the_extras(rollout, tmp_path):
    rollout.settings["gains"] = {"Kp": [50.0, 40.0]}  # a command's own key
    try:
        back = ftc.Rollout.load(rollout.save(tmp_path / "r.npz"))
    finally:
        del rollout.settings["gains"]
    assert back.settings.extra == {"gains": {"Kp": [50.0, 40.0]}}
    assert back.settings.to_dict() == {
        **rollout.settings,
        "gains": {"Kp": [50.0, 40.0]},
    }
    assert isinstance(back.settings.dt, float)


def test_a_file_written_before_loads_and_writes_back_the_same(tmp_path):
    """A rollout saved by 0.1: the plant was a name, there was no engine,
    pipeline or joint names. It loads; absent keys stay absent."""
    old = {
        "dt": 1e-3,
        "t_final": 0.002,
        "controller": "FIDC",
        "plant": "paper_2dof",
        "q0": [0.0, 0.0],
        "substeps": 1,
    }
    meta = {
        "settings": old,
        "success": True,
        "status": 0,
        "message": "the rollout reached t_final",
        "format": 1,
    }
    z = np.zeros((3, 2))
    arrays = dict(
        t=np.arange(3) * 1e-3, q=z, v=z, tau=z, q_d=z, v_d=z, a_d=z, e=z, de=z
    )
    np.savez(tmp_path / "old.npz", meta=np.array(json.dumps(meta)), **arrays)
    ro = ftc.Rollout.load(tmp_path / "old.npz")
    assert ro.settings == old and dict(ro.settings) == old
    assert ro.settings.plant == "paper_2dof" and ro.engine == "numpy"
    assert ro.settings.extra == {"substeps": 1}
    again = ftc.Rollout.load(ro.save(tmp_path / "again.npz"))
    assert dict(again.settings) == old


def test_a_dict_given_to_rollout_becomes_the_record():
    ro = zero_rollout(
        2,
        1,
        settings={"dt": 0.5, "mine": 1},
    )
    assert isinstance(ro.settings, RolloutSettings)
    assert ro.dt == 0.5 and ro.settings.extra == {"mine": 1}
    assert dict(ro.settings) == {"dt": 0.5, "mine": 1}
    with pytest.raises(KeyError):
        ro.settings["t_final"]
