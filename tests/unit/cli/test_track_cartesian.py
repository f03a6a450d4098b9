"""``ftc track ROBOT --frame NAME --path FILE``: a Cartesian target."""

from __future__ import annotations

import json

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cartesian import Circle, PoseSamples, poses
from finite_time_ctrl.cli import main

POSTURE = [0.0, -1.2, 1.5, -1.9, -1.57, 0.0]  # the UR5's elbow bent [rad]
CENTER = ",".join(str(x) for x in POSTURE)


@pytest.fixture(scope="module")
def circle_csv(tmp_path_factory):
    robot = ftc.load_robot("ur5")
    p, R = poses(robot, "tool0", np.array([POSTURE]))
    circle = Circle.starting_at(p[0], R[0], 0.05, 0.5, normal=(1, 0, 0))
    t = np.linspace(0.0, 1.2, 61)
    path = PoseSamples(t, *circle.sample(t))
    return path.to_file(tmp_path_factory.mktemp("path") / "circle.csv")


def _track(out, path, *extra):
    return main(
        [
            "track",
            "ur5",
            "--frame",
            "tool0",
            "--path",
            str(path),
            "--center",
            CENTER,
            "--t-final",
            "1.0",
            "--initial-offset",
            "0",
            "--out",
            str(out),
            *extra,
        ]
    )


def test_a_path_file_is_tracked_by_the_task_space_law(tmp_path, circle_csv):
    out = tmp_path / "run"
    assert _track(out, circle_csv, "--controller", "task_fidc") == 0
    report = json.loads((out / "metrics.json").read_text())
    cart = report["cartesian"]
    assert cart["frame"] == "tool0" and cart["ik"]["max_position_error"] < 1e-9
    # Started at rest on the circle, settled within half the run: within
    # the targets of docs/cartesian.md.
    assert cart["after_settling"]["max_position_error"] < 1e-6
    assert cart["after_settling"]["max_orientation_error"] < 1e-5
    assert {"cartesian_errors.png", "cartesian_path.png"} <= {
        p.name for p in out.iterdir()
    }
    ro = ftc.Rollout.load(out / "rollout.npz")
    assert ro.settings["cartesian"]["frame"] == "tool0"
    law = ro.settings.pipeline["law"]["parameters"]
    assert law["frame"] == "tool0"


def test_a_joint_space_law_tracks_the_ik_reference(tmp_path, circle_csv):
    out = tmp_path / "fidc"
    assert _track(out, circle_csv, "--controller", "fidc", "--no-figures") == 0
    cart = json.loads((out / "metrics.json").read_text())["cartesian"]
    assert cart["after_settling"]["max_position_error"] < 1e-6


def test_a_bad_path_file_is_one_line_naming_it(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("0,1,2,3\n1,1,2,3\n")
    assert _track(tmp_path / "x", bad) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.csv line 1: 4 columns" in err[0]
