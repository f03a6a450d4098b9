"""``ftc paper``: the main job writes what the README promises."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from finite_time_ctrl import Rollout, metrics
from finite_time_ctrl.cli import main
from finite_time_ctrl.metrics_document import rounded

KEYS = {
    "tau0",
    "peak_abs_tau",
    "t_peak_abs_tau",
    "settling_time",
    "final_abs_e",
    "final_abs_de",
    "rms_e",
    "rms_tau",
    "tau_rms_second_difference",
}


@pytest.fixture(scope="module")
def paper_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    assert main(["paper", "--out", str(out)]) == 0
    return out


def test_metrics_json_layout(paper_out):
    doc = json.loads((paper_out / "metrics.json").read_text())
    assert list(doc["controllers"]) == ["FIDC", "IDC", "CTSM", "CFPD+"]
    for entry in doc["controllers"].values():
        assert len(entry["joints"]) == 2
        for joint in entry["joints"]:
            assert set(joint) == KEYS
            assert list(joint["settling_time"]) == ["1e-2", "1e-3", "1e-4"]


def test_rollouts_are_the_papers_setup_and_match_the_metrics(paper_out):
    doc = json.loads((paper_out / "metrics.json").read_text())
    for name in ("FIDC", "IDC", "CTSM", "CFPD+"):
        ro = Rollout.load(paper_out / f"{name}.npz")
        assert ro.controller_name == {"CFPD+": "CFPDPlus"}.get(name, name)
        assert len(ro) == 5001 and ro.t[-1] == pytest.approx(5.0)
        np.testing.assert_array_equal(ro.q[0], [2.0, -1.0])
        # metrics.json carries 12 significant digits (report.rounded).
        assert doc["controllers"][name]["joints"] == rounded(
            metrics.joint_metrics(ro)
        )


def test_metrics_json_says_what_it_is(paper_out):
    """Units, the settings that made the numbers, and the versions."""
    import pinocchio as pin

    import finite_time_ctrl as ftc

    doc = json.loads((paper_out / "metrics.json").read_text())
    assert doc["units"]["settling_time"].startswith("s")
    assert doc["units"]["peak_abs_tau"] == "N m"
    assert doc["versions"] == {
        "finite_time_ctrl": ftc.__version__,
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
    }
    s = doc["settings"]
    assert (s["robot"], s["dt"], s["t_final"]) == ("paper_2dof", 0.001, 5.0)
    assert s["q0"] == [2.0, -1.0] and s["plant"]["integrator"] == "rk4"
    assert s["plant"]["class"] == "finite_time_ctrl.plants.PinocchioPlant"
    assert s["engine"] == "cpp" or s["engine_reason"]
    assert doc["controllers"]["FIDC"]["gains"]["Kp"] == [50.0, 40.0]
    # Settling times are whole periods: 1.215 s, never 1.2150000000000001.
    text = (paper_out / "metrics.json").read_text()
    assert "000000000" not in text and "99999999" not in text


def test_ten_figures_are_pngs(paper_out):
    for k in range(1, 11):
        data = (paper_out / f"fig{k:02d}.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_table_is_printed(tmp_path, capsys):
    assert main(["paper", "--out", str(tmp_path), "--no-figures"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].split()[:3] == ["controller", "joint", "tau(0)"]
    for name in ("FIDC", "IDC", "CTSM", "CFPD+"):
        assert f"\n{name} " in out
    assert not list(tmp_path.glob("*.png"))


def test_python_dash_m_and_bad_usage():
    ok = subprocess.run(
        [sys.executable, "-m", "finite_time_ctrl", "--help"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert ok.returncode == 0 and "paper" in ok.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "finite_time_ctrl", "nonsense"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert bad.returncode == 2 and "invalid choice" in bad.stderr
