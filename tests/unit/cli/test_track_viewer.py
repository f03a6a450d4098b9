"""``ftc track --html`` and ``--meshcat``: the replay of a tracked rollout."""

from __future__ import annotations

import signal
import urllib.request

from finite_time_ctrl.cli import main
from tests.viewer_testing import port_is_free, start_ftc

TRACK = ["track", "paper_2dof", "--t-final", "0.2", "--dt", "1e-3"]


def test_track_writes_an_html_replay(tmp_path, capsys):
    page = tmp_path / "replay.html"
    code = main([*TRACK, "--out", str(tmp_path), "--html", str(page)])
    assert code == 0
    text = page.read_text()
    assert text.startswith("<!DOCTYPE html>") and len(text) > 100_000
    assert f"wrote {page}" in capsys.readouterr().out


def test_track_meshcat_serves_until_ctrl_c(tmp_path):
    proc, url, port = start_ftc(
        *TRACK,
        "--out",
        str(tmp_path),
        "--meshcat",
        "--port",
        "0",
    )
    try:
        with urllib.request.urlopen(url, timeout=10) as response:
            assert response.status == 200
        assert (tmp_path / "rollout.npz").is_file()  # outputs come first
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=30)  # reads and closes the pipes
    assert proc.returncode == 130
    assert port_is_free(port)
