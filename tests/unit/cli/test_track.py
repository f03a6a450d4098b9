"""``ftc track`` and ``ftc robots`` as a user runs them."""

from __future__ import annotations

import json

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from finite_time_ctrl.metrics_document import rounded


def test_track_panda_converges_and_writes_its_outputs(tmp_path, capsys):
    out = tmp_path / "panda"
    status = main(
        [
            "track",
            "panda",
            "--controller",
            "fidc",
            "--t-final",
            "1.5",
            "--dt",
            "1e-3",
            "--out",
            str(out),
            "--check-limits",
            "error",
        ]
    )
    assert status == 0
    names = {p.name for p in out.iterdir()}
    assert {
        "metrics.json",
        "rollout.npz",
        "errors.png",
        "torques.png",
    } <= names
    report = json.loads((out / "metrics.json").read_text())
    joints = report["controllers"]["FIDC"]["joints"]
    # Same per-joint layout as ftc paper: metrics.joint_metrics.
    rollout = ftc.Rollout.load(out / "rollout.npz")
    assert joints == rounded(ftc.metrics.joint_metrics(rollout))
    assert len(joints) == 8
    # Converged from the 0.1 rad (fingers: 0.25 of their range) offset.
    assert max(j["final_abs_e"] for j in joints) < 1e-5
    assert "reached t_final" in capsys.readouterr().out


@pytest.mark.parametrize("controller", ["idc", "ctsm", "cfpd"])
def test_track_other_controllers_with_a_gains_file(tmp_path, controller):
    gains = {
        "idc": '{"Kp": 80, "Kd": 20}',
        "ctsm": "beta = 0.5\ngamma = 1.5\nk1 = 25\nk2 = 20\nr = 0.2\n",
        "cfpd": '{"Kp": [60, 60], "Kd": [20, 20], "a1": 0.6}',
    }[controller]
    path = tmp_path / ("g.toml" if controller == "ctsm" else "g.json")
    path.write_text(gains)
    status = main(
        [
            "track",
            "paper_2dof",
            "--controller",
            controller,
            "--gains",
            str(path),
            "--t-final",
            "1",
            "--no-figures",
            "--out",
            str(tmp_path / controller),
            "--saturate",
        ]
    )
    assert status == 0
    report = json.loads((tmp_path / controller / "metrics.json").read_text())
    (entry,) = report["controllers"].values()
    assert "saturation_fraction" in entry["joints"][0]
    if controller == "idc":
        assert "Kp=[80., 80.]" in entry["controller"]


def test_track_continuous_and_file_trajectories(tmp_path):
    t = np.linspace(0, 1, 21)
    angles = np.column_stack([0.3 * np.sin(3 * t), 2.0 * t])
    np.savez(tmp_path / "ref.npz", t=t, q=angles)
    status = main(
        [
            "track",
            "double_pendulum_continuous",
            "--trajectory",
            "file",
            "--file",
            str(tmp_path / "ref.npz"),
            "--t-final",
            "1",
            "--no-figures",
            "--out",
            str(tmp_path / "o"),
        ]
    )
    assert status == 0


@pytest.mark.parametrize(
    "argv, message",
    [
        (["track", "pandaa"], "did you mean panda"),
        (["track", "ur5", "--gain", "Kp=1,2"], "Kp has shape (2,)"),
        (["track", "ur5", "--gain", "a1=1.5"], "open interval (0, 1)"),
        (
            ["track", "ur5", "--controller", "idc", "--gain", "a1=0.5"],
            "a1 not a gain of idc",
        ),
        (["track", "ur5", "--gain", "Kd=abc"], "--gain Kd must be a number"),
        (["track", "ur5", "--gain", "Kd"], "--gain takes NAME=X"),
        (["track", "ur5", "--controller", "fidcc"], "did you mean fidc"),
        (["track", "ur5", "--sensor", "encoder"], "did you mean encoders"),
        (
            ["track", "ur5", "--sensor", "noise:sigma=1"],
            "no parameter 'sigma'; its parameters are q_noise, v_noise, seed",
        ),
        (["track", "ur5", "--sensor", "noise:q_noise=-1"], "q_noise must be"),
        (["track", "ur5", "--plant", "gazebo"], "no plant is named 'gazebo'"),
        (["track", "ur5", "--center", "0,0"], "--center has 2 values"),
        (["track", "ur5", "--trajectory", "file"], "needs --file"),
        (["track", "ur5", "--gains", "missing.toml"], "gains file not found"),
    ],
)
def test_track_bad_input_is_one_line_and_exit_2(
    tmp_path, capsys, argv, message
):
    status = main([*argv, "--out", str(tmp_path / "x"), "--no-figures"])
    err = capsys.readouterr().err
    assert status == 2
    assert message in err and err.count("\n") == 1


def test_robots_lists_the_example_robot_data_arms(capsys):
    assert main(["robots", "--json"]) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert rows["panda"]["nq"] == 8 and rows["panda"]["joints"] == 9
    assert rows["kinova"]["nq"] == 9 and rows["kinova"]["nv"] == 6
    assert rows["ur5"]["source"].startswith("example-robot-data")
    assert all(r["error"] is None for r in rows.values())


def test_track_figures_label_each_axis_with_its_joints_unit(tmp_path):
    """Observed: units only in titles ("[rad or m]" on any arm), 6-7 pt
    labels, and the wrapper's class as the controller's name."""
    import matplotlib

    from tests.unit._urdf import arm_urdf, write

    urdf = write(tmp_path, arm_urdf(elbow_type="prismatic"))
    with matplotlib.rc_context({"svg.fonttype": "none"}):
        assert (
            main(
                [
                    "track",
                    str(urdf),
                    "--t-final",
                    "0.1",
                    "--format",
                    "svg",
                    "--out",
                    str(tmp_path / "o"),
                ]
            )
            == 0
        )
    errors = (tmp_path / "o" / "errors.svg").read_text()
    torques = (tmp_path / "o" / "torques.svg").read_text()
    assert "|e| [rad]" in errors and "|e| [m]" in errors
    assert "τ [N m]" in torques and "τ [N]" in torques
    assert "rad or m" not in errors and "time [s]" in errors
    assert "FIDC" in errors
