"""Stages of another package, through entry points, in every command.

A plugin package is installed in a temporary folder as pip installs one:
the package and its ``.dist-info`` with ``entry_points.txt``, on the
``ftc`` subprocess's import path. Its law runs in ``ftc track``, ``ftc
compare`` and a study, and its sensor in ``ftc track`` and a study spec;
a broken or clashing plugin is one line and exit 2 in the commands that
read its kind, and no other command notices it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

LAW = '''
import numpy as np

from finite_time_ctrl import InverseDynamicsController
from finite_time_ctrl.gains import diagonal_gain


class TanhPD(InverseDynamicsController):
    """u = a_d - a_max tanh((Kp e + Kd de) / a_max): a saturated PD."""

    gain_names = ("Kp", "Kd", "amax")
    default_gains = {"Kp": 40.0, "Kd": 20.0, "amax": 300.0}
    gain_help = "Kp=40 Kd=20 amax=300"

    def __init__(self, robot, *, Kp, Kd, amax):
        super().__init__(robot)
        self.Kp = diagonal_gain(Kp, robot.nv, "Kp", "TanhPD")
        self.Kd = diagonal_gain(Kd, robot.nv, "Kd", "TanhPD")
        self.amax = diagonal_gain(amax, robot.nv, "amax", "TanhPD")

    def acceleration(self, e, de, a_d):
        s = (self.Kp * e + self.Kd * de) / self.amax
        return a_d - self.amax * np.tanh(s)
'''

SENSOR = '''
import numpy as np

from finite_time_ctrl.sensors import Measurement, Sensor


class Biased(Sensor):
    """Positions read with a constant bias [rad] on every joint."""

    parameter_names = ("bias",)

    def __init__(self, robot, bias=0.0):
        super().__init__(robot)
        self.bias = float(bias)

    def measure(self, q, v, state, *, t, dt):
        return Measurement(q + self.bias, v), state
'''


def _install(root, name, modules, entry_points):
    """Write a package and its dist-info, as pip would, under ``root``."""
    package = root / name
    package.mkdir()
    (package / "__init__.py").write_text("")
    for module, source in modules.items():
        (package / f"{module}.py").write_text(textwrap.dedent(source))
    info = root / f"{name}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(
        f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n"
    )
    lines = []
    for group, entries in entry_points.items():
        lines.append(f"[{group}]")
        lines += [f"{k} = {v}" for k, v in entries.items()]
    (info / "entry_points.txt").write_text("\n".join(lines) + "\n")


def _ftc(args, root, cwd):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(root), *filter(None, [env.get("PYTHONPATH")])]
    )
    return subprocess.run(
        [sys.executable, "-m", "finite_time_ctrl", *args],
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        timeout=600,
    )


@pytest.fixture
def plugin(tmp_path):
    root = tmp_path / "site"
    root.mkdir()
    _install(
        root,
        "ftc_demo_plugin",
        {"laws": LAW, "sensors": SENSOR},
        {
            "finite_time_ctrl.controllers": {
                "tanh_pd": "ftc_demo_plugin.laws:TanhPD"
            },
            "finite_time_ctrl.sensors": {
                "biased": "ftc_demo_plugin.sensors:Biased"
            },
        },
    )
    return root


def test_a_plugin_law_and_sensor_run_in_ftc_track(plugin, tmp_path):
    out = tmp_path / "track"
    run = _ftc(
        [
            "track",
            "paper_2dof",
            "--controller",
            "tanh_pd",
            "--gain",
            "amax=150",
            "--gain",
            "Kp=400",
            "--gain",
            "Kd=40",
            "--sensor",
            "biased:bias=0.01",
            "--t-final",
            "2",
            "--no-figures",
            "--out",
            str(out),
        ],
        plugin,
        tmp_path,
    )
    assert run.returncode == 0, run.stderr
    doc = json.loads((out / "metrics.json").read_text())
    (entry,) = doc["controllers"].values()
    assert entry["gains"]["amax"] == [150.0, 150.0]
    assert entry["pipeline"]["law"]["class"].endswith("laws.TanhPD")
    assert entry["pipeline"]["sensor"]["parameters"] == {"bias": 0.01}
    # The bias is what the law sees: the measured error obeys
    # e'' + Kd e' + Kp e = 0 up to the model evaluated 0.01 rad off (a
    # gravity error of a few per cent of the bias through Kp = 400), so
    # the arm rests about the bias away.
    for joint in entry["joints"]:
        assert abs(joint["final_abs_e"] - 0.01) < 0.1 * 0.01
    listing = _ftc(["track", "--help"], plugin, tmp_path)
    assert "tanh_pd" in listing.stdout and "biased" in listing.stdout


def test_a_plugin_law_runs_in_ftc_compare_and_a_study(plugin, tmp_path):
    out = tmp_path / "cmp"
    run = _ftc(
        [
            "compare",
            "--controllers",
            "tanh_pd,idc",
            "--scenarios",
            "nominal",
            "--seeds",
            "1",
            "--t-final",
            "0.2",
            "--workers",
            "2",
            "--no-figures",
            "--quiet",
            "--out",
            str(out),
        ],
        plugin,
        tmp_path,
    )
    assert run.returncode == 0, run.stderr
    import pandas as pd

    table = pd.read_parquet(out / "table.parquet")
    assert set(table["controller"]) == {"tanh_pd", "idc"}
    assert table["success"].all()
    spec = tmp_path / "study.toml"
    spec.write_text(
        textwrap.dedent(
            """
            name = "plugin"
            t_final = 0.2
            seeds = 1
            [robot]
            name = "paper_2dof"
            [controllers.tanh_pd]
            Kp = 40.0
            Kd = 20.0
            amax = 300.0
            [stages]
            sensor = [{ name = "biased", bias = 0.001 }]
            [factors]
            "gain.Kp" = { values = [30.0, 50.0] }
            """
        )
    )
    study_out = tmp_path / "study"
    run = _ftc(
        ["study", str(spec), "--out", str(study_out), "--workers", "2"],
        plugin,
        tmp_path,
    )
    assert run.returncode == 0, run.stderr
    table = pd.read_parquet(study_out / "table.parquet")
    assert len(table) == 2 * 2  # two points, two joints
    assert table["success"].all()


def test_a_broken_plugin_is_one_line_and_touches_no_other_command(tmp_path):
    root = tmp_path / "site"
    root.mkdir()
    _install(
        root,
        "ftc_broken_plugin",
        {"laws": "raise RuntimeError('no license server')\n"},
        {
            "finite_time_ctrl.controllers": {
                "mylaw": "ftc_broken_plugin.laws:MyLaw"
            }
        },
    )
    run = _ftc(
        [
            "track",
            "paper_2dof",
            "--t-final",
            "0.1",
            "--no-figures",
            "--out",
            str(tmp_path / "o"),
        ],
        root,
        tmp_path,
    )
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1, run.stderr
    assert "plugin 'mylaw'" in lines[0]
    assert "ftc_broken_plugin" in lines[0] and "no license server" in lines[0]
    assert "Traceback" not in run.stderr
    # Commands that do not read the laws do not notice it.
    robots = _ftc(["robots"], root, tmp_path)
    assert robots.returncode == 0 and "paper_2dof" in robots.stdout
    help_text = _ftc(["track", "--help"], root, tmp_path)
    assert help_text.returncode == 0 and "not loaded: plugin 'mylaw'" in (
        help_text.stdout
    )


def test_a_plugin_taking_a_built_in_name_is_refused_naming_both(tmp_path):
    root = tmp_path / "site"
    root.mkdir()
    _install(
        root,
        "ftc_clash_plugin",
        {"laws": LAW},
        {
            "finite_time_ctrl.controllers": {
                "fidc": "ftc_clash_plugin.laws:TanhPD"
            }
        },
    )
    run = _ftc(
        [
            "compare",
            "--controllers",
            "idc",
            "--scenarios",
            "nominal",
            "--out",
            str(tmp_path / "c"),
        ],
        root,
        tmp_path,
    )
    assert run.returncode == 2
    assert "name 'fidc'" in run.stderr
    assert "ftc_clash_plugin" in run.stderr
    assert "finite_time_ctrl.controllers.fidc.FIDC" in run.stderr


def test_two_laws_with_clashing_gain_names_both_run(plugin, tmp_path):
    """The defect: a law with a gain named kp (beside FIDC's Kp), or dt,
    crashed every subcommand with argparse.ArgumentError."""
    root = tmp_path / "clash"
    root.mkdir()
    _install(
        root,
        "ftc_kp_plugin",
        {
            "laws": LAW.replace('"Kp", "Kd", "amax"', '"kp", "dt", "amax"')
            .replace(
                "self.Kp = diagonal_gain(Kp,", "self.kp = diagonal_gain(kp,"
            )
            .replace(
                "self.Kd = diagonal_gain(Kd,", "self.dt = diagonal_gain(dt,"
            )
            .replace("*, Kp, Kd, amax", "*, kp, dt, amax")
            .replace('{"Kp": 40.0, "Kd": 20.0', '{"kp": 40.0, "dt": 20.0')
            .replace(
                "self.Kp * e + self.Kd * de", "self.kp * e + self.dt * de"
            )
        },
        {
            "finite_time_ctrl.controllers": {
                "lower": "ftc_kp_plugin.laws:TanhPD"
            }
        },
    )
    for args in (["robots"], ["track", "--help"]):
        assert _ftc(args, root, tmp_path).returncode == 0
    run = _ftc(
        [
            "track",
            "paper_2dof",
            "--controller",
            "lower",
            "--gain",
            "kp=30",
            "--t-final",
            "0.2",
            "--no-figures",
            "--out",
            str(tmp_path / "o"),
        ],
        root,
        tmp_path,
    )
    assert run.returncode == 0, run.stderr
