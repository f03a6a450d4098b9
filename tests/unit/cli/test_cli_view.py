"""``ftc view`` and ``ftc paper --html``: pages written, servers cleaned up.

The live server is checked from outside, as a user would meet it: ``ftc
view`` runs in a subprocess, its printed URL must answer, and after SIGINT
(Ctrl-C) or SIGTERM the process must be gone with no child left and its
port free.
"""

from __future__ import annotations

import re
import signal
import urllib.request

import numpy as np
import pytest

import finite_time_ctrl as ftc
from finite_time_ctrl.cli import main
from tests.rollouts import zero_rollout
from tests.viewer_testing import (
    children,
    paper_rollout,
    port_is_free,
    start_view,
)


@pytest.fixture(scope="module")
def saved_rollout(tmp_path_factory):
    r = paper_rollout(ftc.load_robot("paper_2dof"), "FIDC", t_final=1.0)
    return r.save(tmp_path_factory.mktemp("rollouts") / "FIDC.npz")


def test_view_html_writes_the_page_and_says_where(
    saved_rollout, tmp_path, capsys
):
    out = tmp_path / "page.html"
    assert main(["view", str(saved_rollout), "--html", str(out)]) == 0
    printed = capsys.readouterr().out
    assert f"wrote {out}" in printed and out.is_file()
    assert '"labels": ["FIDC"]' in out.read_text()


def test_view_of_an_unknown_robot_says_how_to_fix_it(tmp_path, capsys):
    r = zero_rollout(
        2,
        2,
        settings={"dt": 1.0, "plant": "no_such"},
    )
    path = r.save(tmp_path / "r.npz")
    assert main(["view", str(path), "--html", str(tmp_path / "x.html")]) == 2
    assert "pass it: --robot NAME_OR_URDF" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv,match",
    [
        (
            ["--fps", "0"],
            r"argument --fps: must be a number in \[1, 240\]; got '0'",
        ),
        (["--speed", "nan"], r"argument --speed: must be a number in \[0.01"),
        (
            ["--fps", "1e9"],
            r"--fps: must be a number in \[1, 240\]; got '1e9'",
        ),
        (
            ["--speed", "1e-9"],
            r"--speed: must be a number in \[0.01, 100\]; got '1e-9'",
        ),
        (
            ["--port", "70000"],
            r"argument --port: must be an integer in "
            r"\[0, 65535\]",
        ),
    ],
)
def test_view_options_are_checked(saved_rollout, capsys, argv, match):
    with pytest.raises(SystemExit) as exc:
        main(["view", str(saved_rollout), *argv])
    assert exc.value.code == 2
    assert re.search(match, capsys.readouterr().err)


def test_view_of_a_file_that_is_not_a_rollout(tmp_path, capsys):
    path = tmp_path / "junk.npz"
    np.savez(path, a=np.zeros(3))
    assert main(["view", str(path)]) == 2
    assert "is not a finite_time_ctrl rollout" in capsys.readouterr().err


def test_paper_html_writes_one_page_per_controller_and_all(
    monkeypatch, tmp_path, capsys
):
    # The real job on 0.2 s instead of 5 s of the paper's setup (the
    # hidden --t-final of ftc paper).
    html_dir = tmp_path / "html"
    assert (
        main(
            [
                "paper",
                "--t-final",
                "0.2",
                "--out",
                str(tmp_path / "out"),
                "--no-figures",
                "--html",
                str(html_dir),
            ]
        )
        == 0
    )
    assert sorted(p.name for p in html_dir.iterdir()) == [
        "CFPD+.html",
        "CTSM.html",
        "FIDC.html",
        "IDC.html",
        "all.html",
    ]
    assert (
        '"labels": ["FIDC", "IDC", "CTSM", "CFPD+"]'
        in (html_dir / "all.html").read_text()
    )
    assert capsys.readouterr().out.count("open it in a browser") == 5


@pytest.mark.parametrize(
    "sig,extra",
    [
        (signal.SIGINT, ("--no-wait",)),  # Ctrl-C while streaming
        (signal.SIGTERM, ("--no-wait",)),  # kill, while streaming
        (signal.SIGINT, ()),  # Ctrl-C while waiting for a browser
    ],
)
def test_view_serves_the_printed_url_and_leaves_nothing(
    saved_rollout, sig, extra
):
    proc, url, port = start_view(saved_rollout, *extra)
    try:
        with urllib.request.urlopen(url, timeout=10) as resp:
            assert resp.status == 200
            assert "MeshCat.Viewer" in resp.read().decode()
        # The server is a thread: no child process to orphan.
        assert children(proc.pid) == []
        assert not port_is_free(port)
        proc.send_signal(sig)
        # 128 + the signal: ftc's own "interrupted" (130) or "terminated
        # (SIGTERM)" (143) exit, after cleanup, as every ftc command.
        assert proc.wait(timeout=20) == 128 + sig
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()
        proc.stderr.close()
    assert port_is_free(port)
    with pytest.raises(OSError):
        urllib.request.urlopen(url, timeout=2)


def test_view_of_a_failed_rollout_draws_its_finite_samples(tmp_path, capsys):
    """Observed: NaN positions ended in an internal LinAlgError."""
    arm = ftc.load_robot("paper_2dof")
    r = paper_rollout(arm, "FIDC", t_final=0.5)
    r.q[200:] = np.nan
    r.fail("the plant diverged at t=0.2 s (a test)")
    path = r.save(tmp_path / "failed.npz")
    out = tmp_path / "failed.html"
    assert main(["view", str(path), "--html", str(out)]) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert (
        "ftc view: warning: rollout 'failed': the positions are not finite "
        "from t=0.2 s on (the plant diverged at t=0.2 s (a test)); drawing "
        "the 200 samples before" in err
    )
    assert out.is_file()


def test_view_of_a_rollout_without_a_finite_sample_is_one_line(
    tmp_path, capsys
):
    arm = ftc.load_robot("paper_2dof")
    r = paper_rollout(arm, "FIDC", t_final=0.1)
    r.q[:] = np.nan
    r.fail("diverged at once (a test)")
    path = r.save(tmp_path / "nan.npz")
    assert main(["view", str(path), "--html", str(tmp_path / "x.html")]) == 2
    err = capsys.readouterr().err
    assert "its first sample holds non-finite positions" in err
    assert err.count("\n") == 1


def test_view_replays_a_rollout_with_locked_joints(tmp_path, capsys):
    """Observed: the rollout did not record its locks; ftc view refused it.

    "q has shape (N, 1) but the robot 'arm' has nq=2": the robot was
    loaded again without the locked joint, and ftc view had no --lock.
    """
    from tests.unit._urdf import arm_urdf, write

    urdf = write(tmp_path, arm_urdf())
    arm = ftc.load_robot(urdf, locked_joints=["elbow"])
    r = ftc.simulate(
        arm,
        ftc.IDC(arm, Kp=25.0, Kd=10.0),
        ftc.trajectories.Sinusoid(arm, 0.2, 2.0),
        [0.1],
        t_final=0.2,
        dt=1e-3,
    )
    assert r.settings["plant_load"]["locked_joints"] == ["elbow"]
    saved = r.save(tmp_path / "locked.npz")
    page = tmp_path / "locked.html"
    assert main(["view", str(saved), "--html", str(page)]) == 0, (
        capsys.readouterr().err
    )
    # --lock names the joints itself (here the same one).
    assert (
        main(["view", str(saved), "--lock", "elbow", "--html", str(page)]) == 0
    )
