"""``ftc track`` on a damped arm: --sampled-damping and --dissipation."""

from __future__ import annotations

import json

import numpy as np

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main


def _track(tmp_path, *options, name="run"):
    out = tmp_path / name
    status = main(
        [
            "track",
            "z1",
            "--t-final",
            "0.2",
            "--no-figures",
            "--out",
            str(out),
            *options,
        ]
    )
    return status, out


def test_track_compensates_a_damped_arm_by_default(tmp_path, capsys):
    """auto: z1 has URDF damping and friction, FIDC is computed-torque."""
    status, out = _track(tmp_path)
    assert status == 0
    text = (out / "metrics.json").read_text()
    doc = json.loads(text)
    (entry,) = doc["controllers"].values()
    assert entry["pipeline"]["law"]["class"].endswith(
        "SampledDampingCompensation"
    )
    assert set(entry["gains"]["Kp"]) == {50.0}  # the compensated FIDC's
    # No warning that the damping cannot be compensated: it is.
    assert "cannot compensate" not in capsys.readouterr().err
    status, off = _track(tmp_path, "--sampled-damping", "off", name="off")
    assert status == 0
    assert (
        "SampledDampingCompensation" not in (off / "metrics.json").read_text()
    )
    assert "--sampled-damping on" in capsys.readouterr().err
    # Compensated, the error after 0.2 s of the transient is smaller.
    e_on = ftc.Rollout.load(out / "rollout.npz").e[-1]
    e_off = ftc.Rollout.load(off / "rollout.npz").e[-1]
    assert np.abs(e_on).max() < np.abs(e_off).max()


def test_track_refuses_to_compensate_a_law_with_its_own_torque(
    tmp_path, capsys
):
    status, _ = _track(
        tmp_path, "--controller", "cfpd", "--sampled-damping", "on"
    )
    assert status == 2
    err = capsys.readouterr().err
    assert "--sampled-damping on needs a computed-torque law" in err
    # auto leaves such a law alone.
    status, out = _track(tmp_path, "--controller", "cfpd", name="auto")
    assert status == 0


def test_track_can_integrate_the_dissipation_explicitly(tmp_path):
    """--dissipation explicit: the plant of before, 173 substeps on z1."""
    status, out = _track(
        tmp_path, "--dissipation", "explicit", "--t-final", "0.05"
    )
    assert status == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert "explicit" in json.dumps(manifest)
    plant = ftc.PinocchioPlant(ftc.load_robot("z1"), dissipation="explicit")
    assert plant.substeps(1e-3) > 100
