"""``ftc paper`` and ``ftc track`` write their outputs as one unit.

Observed: a manifest written last, the previous
output kept by a failed run, one run at a time per directory, an
interrupted ``ftc paper`` keeping the controllers it finished, and no
non-finite figure written as a result.
"""

from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest

import finite_time_ctrl.paper as paper_module
from finite_time_ctrl import Rollout, metrics
from finite_time_ctrl.cli import main
from finite_time_ctrl.outputs import LOCK, MANIFEST, output_status

TRACK = ["track", "paper_2dof", "--t-final", "0.02", "--no-figures"]
PAPER = ["paper", "--t-final", "0.02", "--no-figures"]


def _snapshot(directory):
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


def test_track_writes_a_manifest_that_verifies(tmp_path):
    assert main([*TRACK, "--out", str(tmp_path)]) == 0
    status = output_status(tmp_path)
    assert status.state == "complete"
    assert set(status.manifest["files"]) == {"metrics.json", "rollout.npz"}
    assert status.manifest["settings"]["t_final"] == 0.02
    assert status.manifest["success"] is True
    assert set(_snapshot(tmp_path)) == {
        "metrics.json",
        "rollout.npz",
        MANIFEST,
    }


def test_a_full_disk_keeps_the_previous_track_output(tmp_path, monkeypatch):
    """Observed: exit 2, with rollout.npz already overwritten, truncated."""
    assert main([*TRACK, "--out", str(tmp_path)]) == 0
    before = _snapshot(tmp_path)

    def savez(f, **arrays):
        f.write(b"PK\x03\x04 a third of a zip")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(np, "savez", savez)
    argv = [*TRACK, "--t-final", "0.03", "--out", str(tmp_path)]
    assert main(argv) == 2
    assert _snapshot(tmp_path) == before
    assert output_status(tmp_path).state == "complete"


def test_a_figure_that_is_not_finite_fails_the_run(
    tmp_path, monkeypatch, capsys
):
    """A result with inf is an error naming it, never Infinity in JSON."""
    assert main([*TRACK, "--out", str(tmp_path)]) == 0
    before = _snapshot(tmp_path)
    real = metrics.joint_metrics

    def overflowing(rollout):
        import dataclasses

        figures = real(rollout)
        figures[1] = dataclasses.replace(
            figures[1], tau_rms_second_difference=float("inf")
        )
        return figures

    monkeypatch.setattr(metrics, "joint_metrics", overflowing)
    assert main([*TRACK, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "metrics.json.controllers.FIDC.joints[1]" in err
    assert "tau_rms_second_difference is inf" in err
    assert _snapshot(tmp_path) == before


# The first run's simulation waits until it is terminated, so the test
# does not depend on how long a real rollout takes (the engine made a
# "long" one finish before the second run had loaded its robot). It waits
# in short sleeps, as a rollout computes in short steps: a SIGTERM the
# kernel delivers to another thread (numpy's BLAS pool) runs its Python
# handler when the main thread next returns to Python, which one long
# sleep would put off for an hour.
_STILL_SIMULATING = """
import importlib, sys, time

def simulating(*args, **kwargs):
    while True:
        time.sleep(0.01)

module = importlib.import_module("finite_time_ctrl.simulate")
module.simulate = simulating
from finite_time_ctrl.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_second_run_into_a_busy_directory_is_refused(tmp_path, capsys):
    """Observed: both exit 0, leaving files from different runs."""
    first = subprocess.Popen(
        [
            sys.executable,
            "-c",
            _STILL_SIMULATING,
            *TRACK,
            "--out",
            str(tmp_path),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    try:
        deadline = time.monotonic() + 60
        while not (tmp_path / LOCK).is_file() or not (
            (tmp_path / LOCK).read_text()
        ):
            assert first.poll() is None, first.stderr.read()
            assert time.monotonic() < deadline
            time.sleep(0.01)
        assert main([*TRACK, "--out", str(tmp_path)]) == 2
        err = capsys.readouterr().err
        assert f"being written by ftc track (PID {first.pid})" in err
        assert output_status(tmp_path).state == "none"  # nothing mixed in
    finally:
        first.terminate()
        _, err = first.communicate(timeout=60)
    # SIGTERM unwound the first run too: no lock, no staging, no files.
    assert first.returncode == 143, err
    assert "ftc track: terminated (SIGTERM)" in err
    assert list(tmp_path.iterdir()) == []


class _InterruptAt:
    """``simulate`` that raises KeyboardInterrupt on its n-th call."""

    def __init__(self, n):
        self.n, self.calls = n, 0
        self.real = paper_module.simulate

    def __call__(self, *args, **kwargs):
        self.calls += 1
        if self.calls == self.n:
            raise KeyboardInterrupt
        return self.real(*args, **kwargs)


def test_ctrl_c_during_paper_keeps_the_finished_controllers(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.setattr(paper_module, "simulate", _InterruptAt(3))
    assert main([*PAPER, "--out", str(tmp_path)]) == 130
    err = capsys.readouterr().err
    assert "ftc paper: interrupted: kept FIDC, IDC" in err
    assert "not done: CTSM, CFPD+" in err
    status = output_status(tmp_path)
    assert status.state == "partial"
    assert status.manifest["done"] == ["FIDC", "IDC"]
    assert status.manifest["missing"] == ["CTSM", "CFPD+"]
    assert set(status.manifest["files"]) == {
        "FIDC.npz",
        "IDC.npz",
        "metrics.json",
    }
    document = json.loads((tmp_path / "metrics.json").read_text())
    assert list(document["controllers"]) == ["FIDC", "IDC"]
    for name in ("FIDC", "IDC"):
        ro = Rollout.load(tmp_path / f"{name}.npz")
        assert ro.success and ro.t[-1] == pytest.approx(0.02)


def test_ctrl_c_before_any_controller_keeps_the_previous_output(
    tmp_path, monkeypatch, capsys
):
    assert main([*PAPER, "--out", str(tmp_path)]) == 0
    before = _snapshot(tmp_path)
    assert output_status(tmp_path).state == "complete"
    monkeypatch.setattr(paper_module, "simulate", _InterruptAt(1))
    assert main([*PAPER, "--out", str(tmp_path)]) == 130
    assert "no controller had finished" in capsys.readouterr().err
    assert _snapshot(tmp_path) == before


def test_a_complete_paper_rerun_replaces_a_partial_one(tmp_path, monkeypatch):
    monkeypatch.setattr(paper_module, "simulate", _InterruptAt(2))
    assert main([*PAPER, "--out", str(tmp_path)]) == 130
    monkeypatch.undo()
    assert main([*PAPER, "--out", str(tmp_path)]) == 0
    status = output_status(tmp_path)
    assert status.state == "complete"
    assert set(status.manifest["files"]) == {
        "metrics.json",
        "FIDC.npz",
        "IDC.npz",
        "CTSM.npz",
        "CFPD+.npz",
    }
