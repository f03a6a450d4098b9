"""``ftc compare``: the table's layout, its seeds, and its errors.

Short runs (0.3 s horizons, two seeds) on the paper's 2-DOF arm, in this
process; docs/compare.md holds the full-length results.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from finite_time_ctrl.cli import main
from finite_time_ctrl.comparison import COLUMNS, SCENARIOS, compare

SHORT = ["--t-final", "0.3", "--executor", "in-process", "--quiet"]


@pytest.fixture(scope="module")
def compare_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    argv = [
        "compare",
        "--controllers",
        "fidc,idc",
        "--scenarios",
        "nominal,velocity_noise",
        "--seeds",
        "2",
        "--out",
        str(out),
        *SHORT,
    ]
    assert main(argv) == 0
    return out


def test_writes_csv_and_parquet_one_row_per_scenario_controller_seed_joint(
    compare_out,
):
    csv = pd.read_csv(compare_out / "table.csv")
    parquet = pd.read_parquet(compare_out / "table.parquet")
    expected = [*COLUMNS, "saturation_fraction", "condition.velocity_noise"]
    assert list(csv.columns) == expected
    assert list(parquet.columns) == expected
    # 2 scenarios x 2 controllers x 2 seeds x 2 joints, each once.
    assert len(parquet) == 16
    keys = ["scenario", "controller", "seed", "joint"]
    assert not parquet.duplicated(keys).any()
    assert set(parquet["scenario"]) == {"nominal", "velocity_noise"}
    assert set(parquet["controller"]) == {"fidc", "idc"}
    assert parquet["success"].all()
    # The CSV holds the Parquet's numbers (to its printed precision).
    np.testing.assert_allclose(
        csv["rms_e"].to_numpy(), parquet["rms_e"].to_numpy(), rtol=1e-12
    )


def test_writes_a_summary_figures_and_a_complete_manifest(compare_out):
    summary = pd.read_csv(compare_out / "summary.csv")
    assert len(summary) == 4  # scenario x controller
    assert (summary["seeds"] == 2).all()
    manifest = json.loads((compare_out / "manifest.json").read_text())
    assert manifest["complete"] is True
    assert manifest["rows"] == 16
    definitions = manifest["settings"]["scenario_definitions"]
    assert [d["name"] for d in definitions] == ["nominal", "velocity_noise"]
    assert definitions[1]["factors"] == {"condition.velocity_noise": 0.01}
    for name in (
        "nominal.png",
        "velocity_noise.png",
        "overview_rms_e.png",
        "table.csv",
        "table.parquet",
    ):
        assert name in manifest["files"]
        assert (compare_out / name).stat().st_size > 0


def _short(seed, scenarios=("nominal", "velocity_noise")):
    return compare(
        "paper_2dof",
        ["fidc", "idc"],
        list(scenarios),
        seeds=2,
        seed=seed,
        t_final=0.3,
    )


def test_the_same_seed_gives_the_same_table_another_seed_other_noise():
    a, b, c = _short(7), _short(7), _short(8)
    pd.testing.assert_frame_equal(a, b)
    noisy = a["scenario"] == "velocity_noise"
    # Nothing is drawn in the nominal scenario: the seed changes nothing.
    pd.testing.assert_frame_equal(a[~noisy], c[~noisy])
    roughness = "tau_rms_second_difference"
    assert not np.allclose(a.loc[noisy, roughness], c.loc[noisy, roughness])
    # Within one run, the two Monte-Carlo seeds draw different noise.
    rows = a[noisy & (a["controller"] == "idc")]
    by_seed = rows.groupby("seed")[roughness].sum()
    assert by_seed[0] != by_seed[1]


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--scenarios", "nominal,windy"], "no scenario is named 'windy'"),
        (["--controllers", "fidc,lqr"], "no controller is named 'lqr'"),
        (["--scenarios", "nominal,,noise"], "comma-separated list"),
        # Observed: grew to 2 GB, ignoring SIGTERM for 12 min.
        (["--seeds", "100000000"], "more than max_members=1000000"),
    ],
)
def test_a_bad_name_exits_2_naming_it(tmp_path, capsys, argv, needle):
    out = tmp_path / "out"
    code = main(["compare", *argv, "--out", str(out), *SHORT])
    err = capsys.readouterr().err
    assert code == 2
    assert needle in err
    assert "Traceback" not in err
    assert not out.exists()  # nothing written, not even the directory


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[scenarios.a\n", "is not a TOML scenario file"),
        # Observed: a RecursionError, as an internal error.
        ("x = " + "[" * 5000 + "]" * 5000, "nests arrays or tables too"),
        ("[scenario.a]\nx = 1\n", "unknown keys ['scenario']"),
        (
            '[scenarios.heavy]\n"plant.payload" = 1.0\n',
            "scenario 'heavy': factor 'plant.payload'",
        ),
        (
            '[scenarios.wet]\n"condition.rain" = 1.0\n',
            "scenario 'wet': factor 'condition.rain'",
        ),
        (
            '[scenarios.gust]\ndisturbance = { kind = "gust", '
            "amplitude = 1.0 }\n",
            "scenario 'gust': disturbance: kind must be one of",
        ),
        (
            '[scenarios.gust]\ndisturbance = { kind = "sine", '
            "amplitude = 1.0, joints = [5] }\n",
            "scenario 'gust': TorqueDisturbance: a joint is a name or an "
            "index in [0, 1]",
        ),
        ('[scenarios."2fast"]\n', "a scenario name is letters"),
        (
            '[scenarios.grid]\n"plant.mass_scale" = { values = [1, 2] }\n',
            "scenario 'grid': factor 'plant.mass_scale': a scenario is one "
            "point",
        ),
        (
            '[scenarios.tuned]\n"gain.Kp" = 20.0\n',
            "scenario 'tuned': factor 'gain.Kp': a scenario sets plant.*",
        ),
        # Observed: an internal TypeError before.
        (
            '[scenarios.big]\ndisturbance = "big"\n',
            "scenario 'big': disturbance must be a table; got 'big'",
        ),
    ],
)
def test_a_bad_scenario_file_exits_2_naming_the_culprit(
    tmp_path, capsys, text, needle
):
    spec = tmp_path / "scenarios.toml"
    spec.write_text(text)
    code = main(
        [
            "compare",
            "--scenarios-file",
            str(spec),
            "--controllers",
            "idc",
            "--out",
            str(tmp_path / "out"),
            *SHORT,
        ]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert needle in err, err
    assert "Traceback" not in err


def test_a_scenario_file_adds_scenarios_and_gains(tmp_path):
    spec = tmp_path / "scenarios.toml"
    spec.write_text(
        """
[scenarios.shoulder_gust]
description = "a 1 Hz torque on the first joint only, heavier links"
"plant.mass_scale" = 1.1
disturbance = { kind = "sine", amplitude = 3.0, joints = [0] }

[controllers.idc]
Kp = 20.0
Kd = 10.0
"""
    )
    out = tmp_path / "out"
    argv = ["compare", "--scenarios-file", str(spec), "--controllers"]
    code = main([*argv, "idc", "--seeds", "1", "--out", str(out), *SHORT])
    assert code == 0
    table = pd.read_parquet(out / "table.parquet")
    assert set(table["scenario"]) == {"shoulder_gust"}
    assert (table["condition.torque_disturbance"] == 3.0).all()
    assert (table["plant.mass_scale"] == 1.1).all()
    settings = json.loads((out / "manifest.json").read_text())["settings"]
    assert settings["scenarios_file"] == str(spec)
    # The file's gains replace IDC's defaults (Kp = 50, Kd = 25).
    assert settings["gains"]["idc"] == {"Kp": 20.0, "Kd": 10.0}


def test_a_payload_sits_at_the_tip_unless_the_scenario_names_a_frame(
    tmp_path,
):
    """1 kg at the tool loads the elbow with up to m g l2 = 12 N m of
    gravity IDC does not know; 1 kg on the elbow's axis loads it only
    through the shoulder's coupling. (The payload once sat on the last
    joint in Pinocchio's order: the rotor's mimic joint, on the elbow's
    axis, so the two scenarios looked alike.)"""
    spec = tmp_path / "scenarios.toml"
    spec.write_text(
        """
[scenarios.elbow]
"plant.payload_mass" = 1.0
payload_frame = "joint2"

[scenarios.tip]
"plant.payload_mass" = 1.0
"""
    )
    out = tmp_path / "out"
    argv = ["compare", "--scenarios-file", str(spec), "--controllers"]
    code = main([*argv, "idc", "--seeds", "1", "--out", str(out), *SHORT])
    assert code == 0
    table = pd.read_parquet(out / "table.parquet").set_index(
        ["scenario", "joint"]
    )
    elbow = table.loc[("elbow", "joint2"), "rms_e"]
    tip = table.loc[("tip", "joint2"), "rms_e"]
    assert tip > 3 * elbow, (tip, elbow)
    settings = json.loads((out / "manifest.json").read_text())["settings"]
    defined = {d["name"]: d for d in settings["scenario_definitions"]}
    assert defined["elbow"]["payload_frame"] == "joint2"
    assert "payload_frame" not in defined["tip"]


def test_list_scenarios_prints_every_built_in_one(capsys):
    assert main(["compare", "--list-scenarios"]) == 0
    header, *lines = capsys.readouterr().out.splitlines()
    assert header.startswith("for paper_2dof: torques sized for")
    assert [line.split()[0] for line in lines] == list(SCENARIOS)


def test_the_panda_example_scenarios_are_valid_on_the_panda():
    """examples/panda_compare_scenarios.toml, as docs/compare.md runs it:
    every scenario builds (its joints exist on the Panda)."""
    from pathlib import Path

    import finite_time_ctrl as ftc
    from finite_time_ctrl.comparison import read_scenarios
    from finite_time_ctrl.disturbances import TorqueDisturbance

    path = Path(__file__).resolve().parents[3] / "examples"
    scenarios, gains = read_scenarios(path / "panda_compare_scenarios.toml")
    assert gains == {}
    robot = ftc.load_robot("panda", locked_joints=["panda_finger_joint1"])
    disturbed = [s for s in scenarios if s.disturbance is not None]
    assert len(disturbed) == 4
    for s in disturbed:
        settings = dict(s.disturbance)
        kind, amplitude = settings.pop("kind"), settings.pop("amplitude")
        d = TorqueDisturbance(robot, kind, amplitude, **settings)
        assert d.joints == (0, 1, 2, 3)  # the shoulder and elbow


def test_docs_describe_every_column_of_the_table():
    from pathlib import Path

    page = Path(__file__).resolve().parents[3] / "docs" / "compare.md"
    text = page.read_text()
    for column in (*COLUMNS, "saturation_fraction"):
        if column.startswith("settling_time_") and column != (
            "settling_time_1e-2"
        ):
            column = "…" + column.removeprefix("settling_time_")
        assert f"`{column}`" in text, column


def test_rollouts_that_were_not_run_exit_3_and_mark_the_output(
    tmp_path, capsys, monkeypatch
):
    """A rollout the study machinery could not run (status -2: a worker
    lost, a member that raised) is no result: ftc compare exited 0 with
    a complete manifest, reporting it among the "failed"."""
    import finite_time_ctrl.comparison as comparison

    real = comparison.compare

    def one_not_run(*args, **kwargs):
        table = real(*args, **kwargs)
        lost = (table["controller"] == "idc") & (table["seed"] == 0)
        table.loc[lost, "status"] = -2
        table.loc[lost, "success"] = False
        table.loc[lost, "message"] = "not run: the worker was lost"
        return table

    monkeypatch.setattr(comparison, "compare", one_not_run)
    out = tmp_path / "c"
    argv = ["compare", "--controllers", "fidc,idc", "--scenarios", "nominal"]
    assert main([*argv, "--out", str(out), *SHORT]) == 3
    err = capsys.readouterr().err
    assert "1 rollouts were not run (not run: the worker was lost)" in err
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["complete"] is False and manifest["not_run"] == 1
