"""``ftc paper``'s extra table and figure: the sampled-data laws."""

from __future__ import annotations

import json

from finite_time_ctrl import load_robot
from finite_time_ctrl.cli import main
from finite_time_ctrl.outputs import output_status
from finite_time_ctrl.paper import paper_rollouts
from finite_time_ctrl.paper_sampled import sampled_data_comparison


def test_ftc_paper_adds_the_sampled_data_table(tmp_path, capsys):
    extra = tmp_path / "sampled"
    argv = ["paper", "--out", str(tmp_path / "paper"), "--no-figures"]
    assert main([*argv, "--sampled-data", str(extra)]) == 0
    printed = capsys.readouterr().out
    assert "sampled-data laws at the paper's 1 ms" in printed
    doc = json.loads((extra / "sampled_data.json").read_text())
    assert list(doc) == ["FIDC", "SD-FIDC", "CTSM", "I-CTSM"]
    # The targets, side by side with the laws they improve.
    assert max(doc["SD-FIDC"]["final_abs_e"]) <= 1e-10
    assert doc["FIDC"]["final_abs_e"][1] > 1e-9
    assert doc["I-CTSM"]["tau_rms_second_difference"][0] <= 1.0
    assert doc["CTSM"]["tau_rms_second_difference"][0] > 100.0
    assert not list(tmp_path.rglob("*.png"))
    # The extra is its own output (manifest and all); the paper's is as
    # without it.
    assert output_status(extra).state == "complete"
    paper = output_status(tmp_path / "paper")
    assert paper.state == "complete"
    assert not any("sampled" in name for name in paper.manifest["files"])


def test_the_extra_figure_is_a_png(tmp_path):
    robot = load_robot("paper_2dof")
    rollouts = paper_rollouts(robot, t_final=0.2)
    written = sampled_data_comparison(
        rollouts, robot, tmp_path, echo=None, t_final=0.2
    )
    assert [p.name for p in written] == [
        "sampled_data.json",
        "sampled_data.png",
    ]
    assert written[1].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
