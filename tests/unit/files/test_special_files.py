"""Files a user names are regular files, checked before they are read.

Observed: ``ftc view /dev/zero`` read 2.5 GB and reported an internal
MemoryError; ``ftc view`` of a FIFO hung for ever. Every reader of a
user's file (rollouts, URDFs, trajectories, TOML and gains files) now
opens it without blocking and refuses anything but a regular file, by
name, before a byte is read.
"""

from __future__ import annotations

import os

import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl._user_files import read_text
from finite_time_ctrl.cli import main
from finite_time_ctrl.exceptions import (
    ModelError,
    RolloutFileError,
    SettingError,
    TrajectoryError,
)
from finite_time_ctrl.trajectories import SampledTrajectory


@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "pipe"
    os.mkfifo(path)  # no writer: opening it blocking would wait for one
    return path


def _readers(arm):
    return {
        "rollout": (ftc.Rollout.load, RolloutFileError),
        "URDF": (ftc.load_robot, ModelError),
        "trajectory file": (
            lambda p: SampledTrajectory.from_file(arm, p),
            TrajectoryError,
        ),
        "gains file": (lambda p: read_text(p, "gains file"), SettingError),
    }


@pytest.mark.parametrize(
    "reader", ["rollout", "URDF", "trajectory file", "gains file"]
)
@pytest.mark.parametrize("special", ["/dev/zero", "fifo", "directory"])
def test_only_a_regular_file_is_read(reader, special, fifo, tmp_path):
    path = {"/dev/zero": "/dev/zero", "fifo": fifo, "directory": tmp_path}[
        special
    ]
    if reader == "URDF" and special != "/dev/zero":
        path = os.fspath(path)  # a name load_robot reads as a path
    read, error = _readers(ftc.load_robot("paper_2dof"))[reader]
    kind = {
        "/dev/zero": "a character device",
        "fifo": "a FIFO",
        "directory": "a directory",
    }[special]
    with pytest.raises(error, match=f"is a regular file; got {kind}"):
        read(path)


def test_ftc_view_of_dev_zero_is_one_line(capsys):
    assert main(["view", "/dev/zero"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "/dev/zero" in err and "got a character device" in err


def test_ftc_view_of_a_fifo_does_not_wait_for_a_writer(fifo, capsys):
    assert main(["view", str(fifo)]) == 2
    assert "got a FIFO" in capsys.readouterr().err
