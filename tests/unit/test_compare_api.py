"""``finite_time_ctrl.compare`` refuses bad requests before any rollout."""

from __future__ import annotations

import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.comparison import SCENARIOS, Scenario, compare
from finite_time_ctrl.exceptions import GainError, SettingError


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"scenarios": ["nominal", "windy"]}, "no scenario is named 'windy'"),
        ({"scenarios": []}, "scenarios is empty"),
        (
            {"scenarios": ["noise", "noise"]},
            r"scenarios named twice: \['noise",
        ),
        ({"controllers": ["fidc", "lqr"]}, "no controller is named 'lqr'"),
        ({"controllers": []}, "controllers is empty"),
        ({"controllers": ["idc", "idc"]}, "a controller is named twice"),
        (
            {"controllers": ["idc"], "gains": {"fidc": {"Kp": 1.0}}},
            r"gains are given for \['fidc'\]",
        ),
        ({"gains": {"idc": {"Kq": 1.0}}}, "the gains of 'idc'"),
        ({"t_final": 0.0105}, "scenario 'nominal': t_final must be"),
        ({"offset": float("nan")}, "offset must be a finite number"),
        ({"seeds": 0}, "seeds must be an integer >= 1"),
    ],
)
def test_a_bad_request_raises_a_setting_error_naming_it(
    paper_arm, kwargs, match
):
    # Short horizons: a request that is not refused would run (briefly).
    defaults = {"scenarios": ["nominal"], "controllers": ["idc"]}
    with pytest.raises(SettingError, match=match):
        compare(paper_arm, **{**defaults, "t_final": 0.01, **kwargs})


def test_a_bad_gain_is_a_gain_error(paper_arm):
    with pytest.raises(GainError, match="a1"):
        compare(
            paper_arm,
            ["fidc"],
            ["nominal"],
            gains={"fidc": {"a1": 1.5}},
            t_final=0.01,
        )


def test_a_scenario_object_runs_beside_built_in_names(paper_arm):
    heavy = Scenario(
        "heavy", {"plant.payload_mass": 0.5}, description="0.5 kg"
    )
    table = compare(
        paper_arm, ["idc"], ["nominal", heavy], seeds=1, t_final=0.05
    )
    assert list(dict.fromkeys(table["scenario"])) == ["nominal", "heavy"]
    heavy_rows = table[table["scenario"] == "heavy"]
    assert (heavy_rows["plant.payload_mass"] == 0.5).all()
    assert (
        table.loc[table["scenario"] == "nominal", "plant.payload_mass"]
        .isna()
        .all()
    )


def test_the_payload_scenario_draws_one_payload_per_seed(paper_arm):
    table = compare(
        paper_arm, ["idc", "fidc"], ["payload"], seeds=3, t_final=0.05
    )
    drawn = table.groupby(["seed", "controller"])["plant.payload_mass"].first()
    low, high = SCENARIOS["payload"].factors["plant.payload_mass"]["uniform"]
    assert drawn.between(low, high).all()
    # Common random numbers: both controllers carry seed s's payload ...
    assert (drawn.xs("idc", level=1) == drawn.xs("fidc", level=1)).all()
    # ... and the seeds draw different ones.
    assert drawn.xs("idc", level=1).nunique() == 3


def test_compare_is_exported_at_the_top_level():
    assert ftc.compare is compare


def test_the_default_controllers_are_the_joint_space_laws(paper_arm):
    """Observed: ``ftc compare`` with no --controllers exited 2 once a
    task-space law was registered (its default ``axes`` is no gain a
    study holds). The default compares every law that tracks the joint
    reference; naming a task-space law says where it is tracked."""
    from finite_time_ctrl import registry

    laws = registry.of("law").classes()
    joint_space = sorted(n for n, c in laws.items() if c.tracks == "joints")
    assert "task_fidc" in laws and "task_fidc" not in joint_space
    table = compare(paper_arm, None, ["nominal"], t_final=0.02)
    assert sorted(set(table["controller"])) == joint_space
    with pytest.raises(SettingError, match="tracks a frame's pose"):
        compare(paper_arm, ["idc", "task_fidc"], ["nominal"], t_final=0.02)
