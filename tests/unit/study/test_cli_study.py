"""``ftc study``: its outputs, its errors, and Ctrl-C then --resume."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.outputs import output_status

from .test_study_spec import SPEC

SRC = Path(ftc.__file__).resolve().parents[1]


def _env():
    # The subprocess imports this tree, not another install.
    path = os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")])
    return dict(os.environ, PYTHONPATH=path, MPLBACKEND="Agg")


#: SPEC with 12 members of 200 000 periods each (chunks of one member:
#: about 0.6 s each on the engine, several seconds on NumPy), for tests
#: that act while a study runs.
LONG_SPEC = (
    SPEC.replace("t_final = 0.1", "t_final = 2.0")
    .replace("dt = 1e-3", "dt = 1e-5")
    .replace("seeds = 2", "seeds = 6")
)
#: The options of a study of LONG_SPEC on two local workers.
LONG_RUN = ["--workers", "2", "--chunk-size", "1", "--no-figures"]


def start_study(*argv, cwd, env=None, **kw):
    """Start ``ftc study ARGV`` in a subprocess (text pipes unless given)."""
    kw = {"stdout": subprocess.PIPE, "stderr": subprocess.PIPE, **kw}
    return subprocess.Popen(
        [sys.executable, "-m", "finite_time_ctrl", "study", *argv],
        cwd=cwd,
        env={**_env(), **(env or {})},
        text=True,
        **kw,
    )


#: ``ftc study`` options of a quick run in this process into ``o``.
IN_PROCESS = ["--out", "o", "--executor", "in-process"]


def error_line(done) -> str:
    """Return the one error line of a run that must exit 2."""
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ftc study: error: ")
    return lines[0]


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
    assert manifest["complete"] is True
    figures = [f for f in manifest["files"] if f.startswith("figures/")]
    assert any("map" in f for f in figures)  # two grid factors: a heat map
    for f in figures:
        assert (out / f).stat().st_size > 1000
    assert output_status(out).state == "complete"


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
    spec.write_text(LONG_SPEC)
    proc = start_study(str(spec), "--out", "o", *LONG_RUN, cwd=tmp_path)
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
    assert {p.name for p in parts.iterdir()} == {*kept, "_study.json"}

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


def _hundred(name, first, step):
    values = ", ".join(str(first + i * step) for i in range(100))
    return f'"{name}" = {{ values = [{values}] }}'


#: Six factors of 100 values each: 10^12 points.
_SIX_FACTORS = "\n".join(
    [
        *(
            _hundred(f"trajectory.{p}", 0.1, 0.01)
            for p in ("amplitude", "frequency", "phase")
        ),
        *(
            _hundred(p, 10, 1)
            for p in ("gain.Kp", "gain.Kd", "plant.payload_mass")
        ),
    ]
)


def _spec_with(top="", robot="", gains="", factors=None, kind="paper"):
    """SPEC with lines added at the top, in [robot], [controllers.fidc]."""
    text = SPEC.replace(
        'name = "paper_2dof"\n', f'name = "paper_2dof"\n{robot}'
    )
    text = text.replace("a1 = 0.5\n", f"a1 = 0.5\n{gains}")
    text = text.replace('kind = "paper"', f'kind = "{kind}"')
    if factors is not None:
        head, _, _ = text.partition("[factors]")
        text = f"{head}[factors]\n{factors}\n"
    return top + text


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        (_spec_with(top="seed = -5\n"), "seed must be an integer >= 0"),
        (
            _spec_with(robot='colour = "red"\n'),
            r"unknown robot options \['colour'\]",
        ),
        (
            _spec_with(gains="Kd = nan\n").replace("Kd = 25.0\n", ""),
            "gain Kd of 'fidc' must be a finite number",
        ),
        (
            _spec_with(top='saturate = "false"\n'),
            "saturate must be true or false; got 'false'",
        ),
        (
            "deep = " + "[" * 5000 + "]" * 5000 + "\n",
            "nests arrays or tables too deeply",
        ),
        (
            _spec_with(factors=_SIX_FACTORS, kind="sinusoid"),
            r"1e\+12 points x 2 seeds\), more than max_members=1000000",
        ),
        (
            _spec_with(top="seeds = 1000000000\n").replace("seeds = 2\n", ""),
            "more than max_members",
        ),
        (_spec_with(top="samples = 1000000000000\n"), "more than max_members"),
        (
            _spec_with(top="samples = 1e12\n"),
            "samples must be an integer >= 1",
        ),
        (
            _spec_with(top="chunk_size = 2.5\n"),
            "chunk_size must be an integer",
        ),
    ],
)
def test_a_bad_spec_is_one_line_and_exit_2(tmp_path, spec, match):
    """Observed: internal errors and tracebacks (a negative seed, an
    unknown [robot] key, a NaN gain written into table.parquet before the
    manifest crashed, a RecursionError), a string taken for true, and
    MemoryError or no start at all for a grid of 10^12 members."""
    (tmp_path / "s.toml").write_text(spec)
    line = error_line(_ftc("study", "s.toml", *IN_PROCESS, cwd=tmp_path))
    assert re.search(match, line), line
    assert not (tmp_path / "o" / "table.parquet").exists()


@pytest.mark.parametrize(
    ("address", "match"),
    [
        ("tcp://", "the host is missing"),
        ("inproc://x", "inproc:// scheduler lives inside one process"),
        ("foo://bar", "reached over tcp://"),
        ("tcp://[::1", "the host is missing or malformed"),
        ("tcp://h:notaport", "the port must be a number in 1..65535"),
        ("tls://h:1", "tls:// needs Dask's TLS settings"),
    ],
)
def test_a_bad_scheduler_address_is_one_line_and_exit_2(
    tmp_path, address, match
):
    (tmp_path / "s.toml").write_text(SPEC)
    done = _ftc(
        "study", "s.toml", "--out", "o", "--scheduler", address, cwd=tmp_path
    )
    line = error_line(done)
    assert match in line, line


@pytest.mark.parametrize(
    ("out", "match"),
    [
        ("nosuchscheme://bucket/sweep", "fsspec knows no nosuchscheme://"),
        ("s3:/bucket/sweep", "looks like a URL whose '//' was lost"),
    ],
)
def test_an_output_url_that_cannot_be_written_is_refused(tmp_path, out, match):
    """Observed: --out s3://bucket/sweep wrote ./s3:/bucket/sweep."""
    (tmp_path / "s.toml").write_text(SPEC)
    done = _ftc(
        "study",
        "s.toml",
        "--out",
        out,
        "--executor",
        "in-process",
        cwd=tmp_path,
    )
    assert match in error_line(done)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def _hold(out, command):
    """A process holding ``out``'s lock as ``command`` until killed."""
    return subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\n"
            "from finite_time_ctrl.outputs import OutputDir\n"
            "with OutputDir(sys.argv[1], sys.argv[2]):\n"
            "    print('locked', flush=True)\n"
            "    time.sleep(600)\n",
            str(out),
            command,
        ],
        stdout=subprocess.PIPE,
        text=True,
        env=_env(),
    )


@pytest.mark.parametrize("holder", ["ftc study", "ftc track"])
def test_a_study_into_a_held_output_is_refused(tmp_path, holder):
    """Observed: ftc study took no lock: two specs into one --out both
    exited 0 with colliding parts, one spec resumed twice at once gave 76
    rows for 40 members, and a folder held by ftc track lost its
    manifest.json to the study."""
    out = tmp_path / "o"
    out.mkdir()
    (out / "manifest.json").write_text('{"the": "holder\'s"}')
    (tmp_path / "s.toml").write_text(SPEC)
    proc = _hold(out, holder)
    try:
        assert proc.stdout.readline().strip() == "locked"
        for extra in ([], ["--resume"]):
            done = _ftc("study", "s.toml", *IN_PROCESS, *extra, cwd=tmp_path)
            line = error_line(done)
            assert f"being written by {holder} (PID {proc.pid})" in line
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()
    assert (out / "manifest.json").read_text() == '{"the": "holder\'s"}'
    assert not (out / "parts").exists()


def _descendants(pid: int) -> set[int]:
    """Return the PIDs of every process below ``pid`` (Linux /proc)."""
    found, todo = set(), [pid]
    while todo:
        parent = todo.pop()
        for task in Path(f"/proc/{parent}/task").glob("*"):
            try:
                children = (task / "children").read_text().split()
            except OSError:
                continue
            for child in map(int, children):
                if child not in found:
                    found.add(child)
                    todo.append(child)
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs /proc")
def test_kill_9_of_the_client_leaves_no_worker_behind(tmp_path):
    """Observed: kill -9 of ftc study --workers 2 left both spawn workers
    (176 MB each) and the resource tracker, still blocked 104 s later."""
    spec = tmp_path / "s.toml"
    spec.write_text(LONG_SPEC)
    proc = start_study(
        str(spec),
        "--out",
        "o",
        *LONG_RUN,
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    parts = tmp_path / "o" / "parts"
    children = set()
    try:
        deadline = time.monotonic() + 180
        while not list(parts.glob("part-*.parquet")):
            assert proc.poll() is None
            assert time.monotonic() < deadline, "no chunk finished in 180 s"
            time.sleep(0.05)
        children = _descendants(proc.pid)
        assert len(children) >= 2  # two workers (and the resource tracker)
        proc.kill()
        proc.wait()
        deadline = time.monotonic() + 120
        while any(_alive(c) for c in children):
            left = [c for c in children if _alive(c)]
            assert time.monotonic() < deadline, left
            time.sleep(0.1)
    finally:
        proc.kill()
        proc.wait()
        for child in children:  # what an old version left behind
            if _alive(child):
                os.kill(child, signal.SIGKILL)


def test_sigterm_is_honoured_while_the_study_is_planned(tmp_path):
    """Observed: a study of 10^8 members ignored SIGTERM for 12 minutes
    while its members were drawn. Here 10^6 members (the limit), drawn
    after the output's lock is taken: SIGTERM once the lock is there."""
    spec = tmp_path / "s.toml"
    spec.write_text(
        _spec_with(
            factors=(
                '"gain.Kp" = { values = [%s] }\n'
                % ", ".join(str(10.0 + i) for i in range(1000))
                + '"initial.offset" = { normal = [0.0, 0.01] }'
            )
        ).replace("seeds = 2", "seeds = 1000")
    )
    proc = start_study(
        str(spec), "--out", "o", "--executor", "in-process", cwd=tmp_path
    )
    lock = tmp_path / "o" / ".ftc.lock"
    try:
        deadline = time.monotonic() + 180
        while not (lock.exists() and lock.read_text()):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the lock did not appear"
            time.sleep(0.01)
        proc.terminate()
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 143, err
    assert "ftc study: terminated (SIGTERM)" in err
    assert not lock.exists()


@pytest.mark.parametrize("damage", ["truncated part", "non-JSON stamp"])
def test_resume_of_a_damaged_output_is_one_line_and_exit_2(tmp_path, damage):
    """Observed: a traceback for a truncated part file or a non-JSON
    study stamp on --resume."""
    (tmp_path / "s.toml").write_text(SPEC)
    argv = ["study", "s.toml", *IN_PROCESS, "--chunk-size", "2"]
    assert _ftc(*argv, "--no-figures", cwd=tmp_path).returncode == 0
    parts = tmp_path / "o" / "parts"
    if damage == "truncated part":
        part = sorted(parts.glob("part-*.parquet"))[0]
        part.write_bytes(part.read_bytes()[:64])
        match = "cannot be read"
    else:
        (parts / "_study.json").write_text("not json")
        match = "_study.json cannot be read"
    line = error_line(_ftc(*argv, "--no-figures", "--resume", cwd=tmp_path))
    assert match in line
