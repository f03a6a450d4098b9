"""The study's definition: factors, members, validation, TOML specs."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from finite_time_ctrl.exceptions import SettingError
from finite_time_ctrl.study import Factor, Study, load_study

from ._studies import small_study


def test_grid_members_cross_the_grid_with_seeds_and_controllers():
    study = Study(
        robot="paper_2dof",
        controllers={
            "fidc": {"Kp": 50.0, "Kd": 25.0, "a1": 0.5},
            "idc": {"Kp": 50.0, "Kd": 25.0},
        },
        factors=(
            Factor("gain.Kp", values=(10.0, 20.0, 30.0)),
            Factor("plant.payload_mass", values=(0.0, 1.0)),
            Factor("initial.offset", uniform=(-0.1, 0.1)),
        ),
        seeds=4,
    )
    m = study.members()
    assert len(m) == 3 * 2 * 4 * 2
    assert m["member"].tolist() == list(range(len(m)))
    combos = set(zip(m["gain.Kp"], m["plant.payload_mass"]))
    assert combos == set(itertools.product((10.0, 20.0, 30.0), (0.0, 1.0)))
    # Common random numbers: both controllers of a point and seed see the
    # same draw; different seeds see different draws.
    draws = m.groupby(["point", "seed"])["initial.offset"]
    assert (draws.nunique() == 1).all()
    assert m.groupby("point")["initial.offset"].nunique().eq(4).all()
    assert m["initial.offset"].between(-0.1, 0.1).all()


def test_members_are_reproducible_from_the_seed():
    a, b = small_study().members(), small_study().members()
    assert a.equals(b)
    other = Study(**{**small_study().__dict__, "seed": 14}).members()
    assert not np.allclose(a["initial.offset"], other["initial.offset"])


def test_random_design_draws_grid_values_among_theirs():
    study = Study(
        robot="paper_2dof",
        controllers={"fidc": {"Kp": 50.0, "Kd": 25.0, "a1": 0.5}},
        factors=(
            Factor("gain.a1", values=(0.3, 0.5)),
            Factor("gain.Kd", loguniform=(5.0, 50.0)),
        ),
        samples=20,
        seeds=2,
    )
    m = study.members()
    assert len(m) == 40
    assert set(m["gain.a1"]) <= {0.3, 0.5}
    assert m["gain.Kd"].between(5.0, 50.0).all()
    # A point keeps its grid draw over its seeds.
    assert (m.groupby("point")["gain.a1"].nunique() == 1).all()


def test_members_with_different_plants_have_different_keys():
    study = small_study()
    rows = study.members().to_dict("records")
    keys = {study.plant_key(r) for r in rows}
    assert keys == {
        (("plant.payload_mass", 0.0),),
        (("plant.payload_mass", 0.5),),
    }


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"name": "gain.a1"}, "exactly one of values"),
        ({"name": "gain.a1", "values": ()}, "has no values"),
        ({"name": "a1", "values": (1,)}, "<target>.<parameter>"),
        ({"name": "gain.a1", "uniform": (2.0, 1.0)}, "low < high"),
        ({"name": "gain.a1", "loguniform": (0.0, 1.0)}, "0 < low"),
        ({"name": "gain.a1", "normal": (0.0, -1.0)}, "std >= 0"),
        ({"name": "gain.a1", "values": (float("nan"),)}, "finite"),
        ({"name": "gain.a1", "values": (0.5,), "uniform": (0, 1)}, "one"),
    ],
)
def test_bad_factors_are_refused_by_name(kwargs, match):
    with pytest.raises(SettingError, match=match):
        Factor(**kwargs)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"controllers": {"nope": {}}}, "no controller is named 'nope'"),
        ({"factors": (Factor("gain.beta", values=(1.0,)),)}, "no gain"),
        ({"factors": (Factor("plant.gravity", values=(1.0,)),)}, "plant"),
        (
            {"factors": (Factor("trajectory.speed", values=(1.0,)),)},
            "takes",
        ),
        (
            {"factors": (Factor("condition.backlash", values=(1.0,)),)},
            "no condition 'backlash'",
        ),
        ({"t_final": 0.2005}, "multiple of dt"),
        ({"dt": -1.0}, "dt must be a finite number > 0"),
        ({"seeds": 0}, "seeds must be an integer >= 1"),
        ({"trajectory": {"kind": "zigzag"}}, "trajectory kind"),
    ],
)
def test_bad_studies_are_refused_by_name(change, match):
    base = {
        "robot": "paper_2dof",
        "controllers": {"fidc": {"Kp": 50.0, "Kd": 25.0, "a1": 0.5}},
        "trajectory": {"kind": "paper"},
    }
    with pytest.raises(SettingError, match=match):
        Study(**{**base, **change})


def test_a_robot_without_recipe_is_refused(paper_arm):
    import finite_time_ctrl as ftc

    bare = ftc.Robot(paper_arm.model)
    with pytest.raises(SettingError, match="no load recipe"):
        Study(robot=bare, controllers={"idc": {"Kp": 1.0, "Kd": 1.0}})


SPEC = """
name = "t"
t_final = 0.1
dt = 1e-3
seeds = 2

[robot]
name = "paper_2dof"

[controllers.fidc]
Kp = 50.0
Kd = 25.0
a1 = 0.5

[trajectory]
kind = "paper"

[factors]
"gain.a1" = { values = [0.4, 0.6] }
"initial.offset" = { normal = [0.0, 0.01] }
"""


def test_toml_spec_gives_the_study(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SPEC)
    study = load_study(path)
    assert study.t_final == 0.1 and study.seeds == 2
    assert [f.name for f in study.factors] == ["gain.a1", "initial.offset"]
    assert study.factors[0].values == (0.4, 0.6)
    assert len(study.members()) == 4
    assert study.payload_frame is None  # omitted: the arm's tip
    path.write_text('payload_frame = "joint2"\n' + SPEC)
    assert load_study(path).payload_frame == "joint2"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("this is = = not toml", "is not a TOML study spec"),
        ("bogus = 1\n" + SPEC, r"unknown keys \['bogus'\]"),
        (SPEC.replace('name = "paper_2dof"', ""), r"\[robot\] needs name"),
        (SPEC.replace("seeds = 2", "seeds = -2"), "seeds must be"),
        (SPEC + '\n[factors."gain.Kp"]\nvalue = [1]\n', "takes one of"),
    ],
)
def test_bad_spec_names_the_file_and_the_key(tmp_path, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(SettingError, match=match) as info:
        load_study(path)
    assert "bad.toml" in str(info.value)


def test_a_robot_ships_as_its_load_recipe(paper_arm):
    """The paper arm has a mimic joint: pickling its model would crash."""
    import functools
    import pickle

    study = Study(
        robot=paper_arm,
        controllers={"idc": {"Kp": 1.0, "Kd": 1.0}},
        trajectory={"kind": "paper"},
    )
    shipped = pickle.loads(pickle.dumps(study))
    assert isinstance(shipped.robot, functools.partial)
    rebuilt = shipped.recipe()
    assert rebuilt.nv == paper_arm.nv and rebuilt.has_mimic
    assert study.describe()["robot"]["recipe"].endswith("load_robot")
    assert study.fingerprint() == shipped.fingerprint()
