"""A study is its content: edited files, changed specs and damaged parts.

Silently wrong or mixed results: none of these may mix the
members of two studies, or reuse a robot built from old bytes.
"""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd
import pytest

from finite_time_ctrl.exceptions import SettingError
from finite_time_ctrl.outputs import output_status
from finite_time_ctrl.study import Factor, Study, run_study, write_outputs

from ._studies import assert_same_table, small_study, urdf_study


def _interrupted(study, out, members, chunk_size=2):
    """Run ``study`` into ``out`` and Ctrl-C it once ``members`` are done."""

    def stop(done, total):
        if done >= members:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(
            study, "in-process", out=out, chunk_size=chunk_size, progress=stop
        )


def test_an_edited_urdf_is_a_new_robot_in_the_same_session(tmp_path):
    """Observed: the in-process executor kept the robot of the first run
    (keyed on the path) after the URDF was edited."""
    urdf = tmp_path / "arm.urdf"
    first = run_study(urdf_study(urdf, mass=1.0), "in-process")
    second = run_study(urdf_study(urdf, mass=3.0), "in-process")
    fresh = run_study(
        urdf_study(tmp_path / "new.urdf", mass=3.0), "in-process"
    )
    assert_same_table(second, fresh)
    # Identical inputs agree to the last bit; tripling a mass does not.
    assert abs(second["rms_tau"] - first["rms_tau"]).max() > 1e-6


def test_resume_after_editing_the_urdf_is_refused(tmp_path):
    """Observed: --resume after editing the URDF mixed old-model and
    new-model members (rms_tau about 967 for members 0-3, 1990 for 4-7)."""
    urdf = tmp_path / "arm.urdf"
    out = tmp_path / "out"
    _interrupted(urdf_study(urdf, mass=1.0), out, 2)
    edited = urdf_study(urdf, mass=3.0)
    with pytest.raises(SettingError, match="another study.*robot file"):
        run_study(edited, "in-process", out=out, resume=True)


def test_resume_with_a_deleted_stamp_or_a_forged_one_is_refused(tmp_path):
    """Observed: delete parts/study.json and some parts, --resume a spec
    with another Kd: the table mixed both specs."""
    study = small_study(t_final=0.05)
    _interrupted(study, tmp_path, 4)
    parts = sorted((tmp_path / "parts").glob("part-*.parquet"))
    assert len(parts) == 2
    parts[0].unlink()
    (tmp_path / "parts" / "_study.json").unlink()
    other_kd = Study(
        **{
            **study.__dict__,
            "controllers": {"fidc": {**study.controllers["fidc"], "Kd": 30.0}},
        }
    )
    with pytest.raises(SettingError, match="no _study.json.*restore it"):
        run_study(other_kd, "in-process", out=tmp_path, resume=True)
    # A stamp written by hand for the new spec: each part keeps its own.
    stamp = {"fingerprint": other_kd.fingerprint()}
    (tmp_path / "parts" / "_study.json").write_text(json.dumps(stamp))
    with pytest.raises(SettingError, match="is not a part of this study"):
        run_study(other_kd, "in-process", out=tmp_path, resume=True)


@pytest.mark.parametrize("damage", ["truncated part", "non-JSON stamp"])
def test_a_damaged_part_or_stamp_refuses_resume_with_the_fix(tmp_path, damage):
    study = small_study(t_final=0.05)
    _interrupted(study, tmp_path, 2)
    (part,) = (tmp_path / "parts").glob("part-*.parquet")
    if damage == "truncated part":
        part.write_bytes(part.read_bytes()[:100])
        match = "cannot be read.*delete it and resume again"
    else:
        (tmp_path / "parts" / "_study.json").write_text("{not json")
        match = "_study.json cannot be read.*restore it, or delete"
    with pytest.raises(SettingError, match=match):
        run_study(study, "in-process", out=tmp_path, resume=True)


def test_a_member_in_two_parts_is_refused(tmp_path):
    """Observed (two resumes at once, chunks of 2 and 3): 76 rows for 40
    members. The lock prevents it; a copy made by hand is refused."""
    study = small_study(t_final=0.05)
    _interrupted(study, tmp_path, 2)
    (part,) = (tmp_path / "parts").glob("part-*.parquet")
    twin = part.with_name("part-000000000-1.parquet")
    twin.write_bytes(part.read_bytes())
    with pytest.raises(SettingError, match=r"member \d+ is in two parts"):
        run_study(study, "in-process", out=tmp_path, resume=True)


def test_pandas_reads_the_parts_folder(tmp_path):
    """Observed: docs/study_cluster.md's pandas.read_parquet("OUT/parts")
    raised ArrowInvalid on parts/study.json."""
    study = small_study(t_final=0.05)
    table = run_study(study, "in-process", out=tmp_path, chunk_size=3)
    parts = pd.read_parquet(tmp_path / "parts")
    assert sorted(parts["member"]) == sorted(table["member"])


def test_one_bad_member_fails_alone(tmp_path):
    """Observed: trajectory.duration = 1e308 marked every member of its
    chunk "not run", and resuming failed the same way every time."""
    study = Study(
        robot="paper_2dof",
        controllers={"idc": {"Kp": 50.0, "Kd": 25.0}},
        factors=(Factor("trajectory.duration", values=(0.1, 1e308)),),
        t_final=0.05,
        seeds=2,
    )
    per = run_study(study, "in-process").groupby("member").first()
    good = per["trajectory.duration"] == 0.1
    assert (per.loc[good, "status"] == 0).all()
    bad = per.loc[~good]
    assert (bad["status"] == -1).all()
    assert bad["message"].str.contains("OverflowError").all()


def test_a_failed_study_leaves_the_previous_output_whole(
    tmp_path, monkeypatch
):
    """Observed: a failed study B into a folder that held study A left B's
    table.parquet and summary.csv beside A's manifest and figures."""
    from finite_time_ctrl.study import _figures

    a = small_study(t_final=0.05)
    table = run_study(a, "in-process", out=tmp_path)
    write_outputs(table, a, tmp_path, figures=True)
    before = {
        p.relative_to(tmp_path): p.read_bytes()
        for p in tmp_path.rglob("*")
        if p.is_file() and "parts" not in p.parts
    }
    assert output_status(tmp_path).state == "complete"
    b = small_study(t_final=0.05, kp=(45.0, 90.0))
    other = run_study(b, "in-process")
    # Beside A's parts, B's outputs are refused outright.
    with pytest.raises(SettingError, match="holds the parts of another"):
        write_outputs(other, b, tmp_path)
    # Without them, B fails while it writes (its figures here).
    shutil.rmtree(tmp_path / "parts")

    def fails(*args, **kwargs):
        raise RuntimeError("the figures failed")

    monkeypatch.setattr(_figures, "draw_figures", fails)
    with pytest.raises(RuntimeError, match="the figures failed"):
        write_outputs(other, b, tmp_path)
    after = {
        p.relative_to(tmp_path): p.read_bytes()
        for p in tmp_path.rglob("*")
        if p.is_file() and "parts" not in p.parts
    }
    assert after == before
    status = output_status(tmp_path)
    assert status.state == "complete"
    assert status.manifest["fingerprint"] == a.fingerprint()
    np.testing.assert_array_equal(
        pd.read_parquet(tmp_path / "table.parquet")["gain.Kp"],
        table["gain.Kp"],
    )
