"""``ftc track`` input that used to leak or be misread: one line, exit 2.

Each case failed before its fix: a
traceback-like internal error (exit 1), an error naming the wrong cause
(``q0`` for ``--initial-offset``), or a silent substitution.
"""

from __future__ import annotations

import re

import pytest

from finite_time_ctrl.cli import main

DEEP = "[" * 100_000 + "]" * 100_000


@pytest.fixture
def files(tmp_path):
    contents = {
        "fifty.json": '{"Kp": "fifty"}',
        "dict.json": '{"Kp": {"joint1": 50}}',
        "bool.json": '{"Kp": true}',
        "huge.json": '{"Kp": 1e400}',
        "deep.json": DEEP,
        "nested.toml": "Kp = [[[1.0]]]",
    }
    for name, text in contents.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "latin1.json").write_bytes('{"Kp": 5\xb0}'.encode("latin-1"))
    return tmp_path


CASES = [
    (["--gains", "{d}/fifty.json"], r"fifty\.json: gain 'Kp' must be a fin"),
    (["--gains", "{d}/dict.json"], r"gain 'Kp' must be .*got \{'joint1'"),
    (["--gains", "{d}/bool.json"], r"gain 'Kp' must be .*got True"),
    (["--gains", "{d}/huge.json"], r"gain 'Kp' must be .*got inf"),
    (["--gains", "{d}/deep.json"], r"deep\.json: not valid JSON: nested too"),
    (["--gains", "{d}/nested.toml"], r"nested\.toml: gain 'Kp' must be"),
    (
        ["--gains", "{d}/latin1.json"],
        r"latin1\.json: a gains file is UTF-8 text",
    ),
    (["--dt", "nan"], r"--dt must be a finite number > 0 \[s\]; got nan"),
    (["--dt", "inf"], r"--dt must be a finite number > 0 \[s\]; got inf"),
    (["--t-final=-inf"], r"--t-final must be a finite number > 0"),
    (["--initial-offset", "nan"], r"--initial-offset must be a finite"),
    (["--initial-offset", "inf"], r"--initial-offset .*got inf"),
    (
        ["--friction", "nan"],
        r"--friction must be a finite number in \[0, 1e\+09\]",
    ),
    (["--center", "nan,0"], r"--center must be finite"),
    (["--amplitude", "1,2,3"], r"--amplitude has 3 values .* 2 joints"),
    (
        ["--trajectory", "quintic", "--duration", "0"],
        r"--duration must be a finite number > 0 \[s\]; got 0\.0",
    ),
    (["--out", ""], r"output directory is the empty path"),
]


@pytest.mark.parametrize("extra, match", CASES, ids=lambda x: str(x)[:45])
def test_bad_track_input_is_one_line_and_exit_2(
    extra, match, files, tmp_path, capsys, monkeypatch
):
    monkeypatch.chdir(tmp_path)  # --out '' must not write here either
    before = sorted(p.name for p in tmp_path.iterdir())
    argv = ["track", "paper_2dof", "--t-final", "0.01", "--no-figures"]
    if "--out" not in extra:
        argv += ["--out", str(tmp_path / "out")]
    status = main(argv + [x.format(d=files) for x in extra])
    err = capsys.readouterr().err
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("ftc track: error: ")
    assert re.search(match, err), err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_paper_refuses_the_empty_output_path(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["paper", "--out", "", "--no-figures"]) == 2
    assert "empty path" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_huge_period_is_a_failed_run(tmp_path, capsys):
    """Observed: --dt 5 --t-final 10 exit 0 with |e| = 6.5e12."""
    out = tmp_path / "out"
    argv = ["track", "paper_2dof", "--dt", "5", "--t-final", "10"]
    assert main(argv + ["--no-figures", "--out", str(out)]) == 1
    assert "state bound" in capsys.readouterr().out
    import json

    report = json.loads((out / "metrics.json").read_text())
    assert report["controllers"]["FIDC"]["success"] is False
