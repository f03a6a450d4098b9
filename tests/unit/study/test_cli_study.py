"""``ftc study``: its outputs, its errors, and Ctrl-C then --resume."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

import finite_time_ctrl as ftc

from .test_study_spec import SPEC

SRC = Path(ftc.__file__).resolve().parents[1]


def _env():
    # The subprocess imports this tree, not another install.
    path = os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")])
    return dict(os.environ, PYTHONPATH=path, MPLBACKEND="Agg")


def _ftc(*argv, cwd, **kw):
    return subprocess.run(
        [sys.executable, "-m", "finite_time_ctrl", *argv],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=_env(),
        timeout=300,
        check=False,
        **kw,
    )


def test_study_writes_table_summary_figures_manifest(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(
        SPEC.replace(
            '"gain.a1"', '"gain.Kp" = { values = [30.0, 60.0] }\n"gain.a1"'
        )
    )
    done = _ftc(
        "study",
        str(spec),
        "--out",
        "o",
        "--executor",
        "in-process",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    # Not a terminal: no bar, at most a progress line every 5 s.
    assert all(
        line.startswith("study: ") for line in done.stderr.splitlines()
    ), done.stderr
    out = tmp_path / "o"
    table = pd.read_parquet(out / "table.parquet")
    assert len(table) == 2 * 2 * 2 * 2  # Kp x a1 x seeds, 2 joints each
    summary = pd.read_csv(out / "summary.csv")
    assert len(summary) == 4 and (summary["members"] == 2).all()
    assert (summary["success_rate"] == 1.0).all()
    # The summary's mean is the mean over seeds of the worst joint.
    worst = table.groupby("member").agg(
        rms=("rms_e", "max"),
        kp=("gain.Kp", "first"),
        a1=("gain.a1", "first"),
    )
    mean = worst.groupby(["kp", "a1"])["rms"].mean().to_numpy()
    pd.testing.assert_series_equal(
        summary["rms_e_mean"],
        pd.Series(mean, name="rms_e_mean"),
        rtol=1e-12,
    )
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["members"] == 8 and manifest["succeeded"] == 8
    assert manifest["study"]["factors"][0]["name"] == "gain.Kp"
    figures = manifest["files"]["figures"]
    assert any("map" in f for f in figures)  # two grid factors: a heat map
    for f in figures:
        assert (out / f).stat().st_size > 1000


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["missing.toml"], "missing.toml"),
        (["s.toml", "--metric", "speed"], "--metric must be one of"),
        (["s.toml", "--workers", "0"], "must be an integer >= 1"),
        (["s.toml", "--scheduler", "nonsense"], "scheduler address"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, argv, match):
    (tmp_path / "s.toml").write_text(SPEC)
    done = _ftc("study", *argv, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    # One error line, last (argparse prints its usage above it).
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith("ftc study: error: ") and match in last


def test_ctrl_c_keeps_finished_chunks_and_resume_finishes(tmp_path):
    spec = tmp_path / "s.toml"
    # 12 chunks of one member of 200 000 periods each: about 0.6 s on the
    # engine (several seconds on NumPy), so the interrupt, sent within
    # 50 ms of the first finished chunk, finds most chunks unfinished.
    # (At 1 000 periods the engine finished all 12 within 72 ms.)
    spec.write_text(
        SPEC.replace("t_final = 0.1", "t_final = 2.0")
        .replace("dt = 1e-3", "dt = 1e-5")
        .replace("seeds = 2", "seeds = 6")
    )
    argv = [
        sys.executable,
        "-m",
        "finite_time_ctrl",
        "study",
        str(spec),
        "--out",
        "o",
        "--workers",
        "2",
        "--chunk-size",
        "1",
        "--no-figures",
    ]
    proc = subprocess.Popen(
        argv,
        cwd=tmp_path,
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    parts = tmp_path / "o" / "parts"
    deadline = time.monotonic() + 120
    while not list(parts.glob("part-*.parquet")):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no chunk finished in 120 s"
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted" in err
    kept = {p.name: p.read_bytes() for p in parts.glob("part-*.parquet")}
    assert 1 <= len(kept) < 12
    for name in kept:  # every part on disk is whole
        assert len(pd.read_parquet(parts / name)) == 2
    # Nothing but whole parts and the study's stamp: no temporary file.
    assert {p.name for p in parts.iterdir()} == {*kept, "study.json"}

    done = _ftc(
        "study",
        str(spec),
        "--out",
        "o",
        "--resume",
        "--workers",
        "2",
        "--chunk-size",
        "1",
        "--no-figures",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    for name, data in kept.items():
        assert (parts / name).read_bytes() == data  # not run again
    table = pd.read_parquet(tmp_path / "o" / "table.parquet")
    assert sorted(table["member"].unique()) == list(range(12))
    assert (table["status"] == 0).all()


@pytest.mark.skipif(sys.platform == "win32", reason="needs a pty")
@pytest.mark.parametrize("quiet", [False, True])
def test_progress_bar_on_a_terminal_unless_quiet(tmp_path, quiet):
    from tests.terminal import run_on_a_terminal

    (tmp_path / "s.toml").write_text(SPEC)
    argv = [
        "study",
        "s.toml",
        "--out",
        "o",
        "--executor",
        "in-process",
        "--no-figures",
    ]
    status, err = run_on_a_terminal(
        argv + (["--quiet"] if quiet else []), cwd=tmp_path, env=_env()
    )
    assert status == 0
    if quiet:
        assert err == ""
    else:
        assert "4/4" in err and "member/s" in err
