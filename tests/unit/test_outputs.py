"""Atomic outputs: files renamed into place, manifest last, one writer."""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from finite_time_ctrl import Rollout
from finite_time_ctrl.outputs import (
    LOCK,
    MANIFEST,
    OutputDir,
    OutputError,
    atomic_write,
    output_status,
)
from tests.rollouts import zero_rollout


def _full_disk(f):
    f.write(b"half of the bytes")
    raise OSError(errno.ENOSPC, "No space left on device")


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "data.bin"
    path.write_bytes(b"the previous, valid content")
    with pytest.raises(OSError, match="No space"):
        atomic_write(path, _full_disk)
    assert path.read_bytes() == b"the previous, valid content"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data.bin"]


def test_an_atomic_file_gets_the_mode_open_would_give(tmp_path):
    """mkstemp's 0600 must not leak into the outputs users share."""
    atomic_write(tmp_path / "new", lambda f: f.write(b"x"))
    open(tmp_path / "plain", "wb").close()
    mode = os.stat(tmp_path / "new").st_mode & 0o777
    assert mode == os.stat(tmp_path / "plain").st_mode & 0o777


def _tiny_rollout(n=4):
    return zero_rollout(
        n,
        2,
        dt=1e-3,
        settings={"dt": 1e-3, "t_final": (n - 1) * 1e-3, "q0": [0.0, 0.0]},
    )


def test_rollout_save_on_a_full_disk_keeps_the_previous_file(
    tmp_path, monkeypatch
):
    """Observed: exit 2, and rollout.npz already truncated."""
    path = tmp_path / "rollout.npz"
    _tiny_rollout().save(path)
    before = path.read_bytes()

    def savez(f, **arrays):
        _full_disk(f)

    monkeypatch.setattr(np, "savez", savez)
    with pytest.raises(OSError):
        _tiny_rollout(7).save(path)
    assert path.read_bytes() == before
    assert len(Rollout.load(path)) == 4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rollout.npz"]


def _run(directory, files, *, complete=True, fail=False):
    with OutputDir(directory, "test", {"k": 1}) as out:
        for name, data in files.items():
            out.write(name, lambda f, data=data: f.write(data))
        if fail:
            raise RuntimeError("the run failed")
        out.commit(complete=complete)


def test_the_manifest_lists_every_file_with_its_checksum(tmp_path):
    _run(tmp_path, {"a.txt": b"alpha", "b.bin": b"\x00\x01"})
    manifest = json.loads((tmp_path / MANIFEST).read_text())
    assert manifest["complete"] is True
    assert manifest["settings"] == {"k": 1}
    assert manifest["files"]["a.txt"] == {
        "sha256": hashlib.sha256(b"alpha").hexdigest(),
        "bytes": 5,
    }
    assert output_status(tmp_path).state == "complete"
    # Nothing else is left: no lock, no staging area, no temporaries.
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "a.txt",
        "b.bin",
        MANIFEST,
    ]


def test_a_failed_run_leaves_the_previous_output_intact(tmp_path):
    _run(tmp_path, {"a.txt": b"old a", "b.txt": b"old b"})
    with pytest.raises(RuntimeError):
        _run(tmp_path, {"a.txt": b"new a"}, fail=True)
    assert (tmp_path / "a.txt").read_bytes() == b"old a"
    status = output_status(tmp_path)
    assert status.state == "complete"
    assert set(status.manifest["files"]) == {"a.txt", "b.txt"}
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "a.txt",
        "b.txt",
        MANIFEST,
    ]


def test_a_rerun_does_not_leave_old_files_beside_new_ones(tmp_path):
    """Observed: old figures beside new metrics after a re-run."""
    _run(tmp_path, {"metrics.json": b"1", "fig01.png": b"old figure"})
    (tmp_path / "notes.txt").write_text("the user's own file")
    _run(tmp_path, {"metrics.json": b"2"})
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [MANIFEST, "metrics.json", "notes.txt"]


def test_a_partial_commit_says_so(tmp_path):
    _run(tmp_path, {"a.txt": b"a"}, complete=False)
    assert output_status(tmp_path).state == "partial"


def test_a_changed_file_is_detected(tmp_path):
    _run(tmp_path, {"a.txt": b"a"})
    (tmp_path / "a.txt").write_bytes(b"b")
    status = output_status(tmp_path)
    assert status.state == "corrupt"
    assert status.problems == ["a.txt: checksum differs from the manifest"]
    assert output_status(tmp_path / "nothing_here").state == "none"


def test_a_live_holder_is_refused_with_its_pid(tmp_path):
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\n"
            "from finite_time_ctrl.outputs import OutputDir\n"
            "with OutputDir(sys.argv[1], 'ftc track'):\n"
            "    print('locked', flush=True)\n"
            "    time.sleep(60)\n",
            str(tmp_path),
        ],
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(OutputError) as info:
            _run(tmp_path, {"a.txt": b"a"})
        assert f"ftc track (PID {holder.pid})" in str(info.value)
        assert "choose another --out" in str(info.value)
    finally:
        holder.kill()
        holder.wait()
        holder.stdout.close()
    # The kernel released the dead holder's lock: the next run proceeds.
    _run(tmp_path, {"a.txt": b"a"})
    assert output_status(tmp_path).state == "complete"


def test_a_stale_lock_file_is_taken_over(tmp_path):
    """A lock file whose holder died (here: a PID that has exited)."""
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (tmp_path / LOCK).write_text(
        json.dumps({"pid": dead.pid, "command": "ftc paper"})
    )
    (tmp_path / ".ftc-staging-123-abc").mkdir()  # what the dead run staged
    _run(tmp_path, {"a.txt": b"a"})
    assert output_status(tmp_path).state == "complete"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", MANIFEST]


def test_the_lock_holds_within_one_process_too(tmp_path):
    """flock conflicts between open files, not only between processes."""
    with OutputDir(tmp_path, "first"):
        fd = os.open(tmp_path / LOCK, os.O_RDWR)
        try:
            with pytest.raises(BlockingIOError):
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        finally:
            os.close(fd)
        with pytest.raises(OutputError, match=r"first \(PID"):
            _run(tmp_path, {})


def test_the_empty_path_is_refused():
    """Observed: --out '' wrote into the current directory."""
    with pytest.raises(OutputError, match="empty path"):
        OutputDir("", "test")


@pytest.mark.parametrize("kind", ["symlink", "dangling symlink", "hard link"])
def test_a_planted_lock_file_is_refused_and_its_target_untouched(
    tmp_path, kind
):
    """Observed: ``ln -s ~/victim out/.ftc.lock`` made the lock open the
    victim and truncate it; a hard link did the same."""
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    if kind != "dangling symlink":
        victim.write_bytes(b"the user's own notes")
    if kind == "hard link":
        os.link(victim, out / LOCK)
    else:
        os.symlink(victim, out / LOCK)
    with pytest.raises(OutputError, match="not a lock file") as info:
        _run(out, {"a.txt": b"a"})
    assert "remove it" in str(info.value)
    if kind == "dangling symlink":
        assert not victim.exists()  # O_CREAT did not make the target
    else:
        assert victim.read_bytes() == b"the user's own notes"
    assert output_status(out).state == "none"


def test_files_in_folders_are_published_and_replaced_as_one_unit(tmp_path):
    _run(tmp_path, {"table.csv": b"1", "figures/a.png": b"A"})
    assert (tmp_path / "figures" / "a.png").read_bytes() == b"A"
    _run(tmp_path, {"table.csv": b"2", "figures/b.png": b"B"})
    assert not (tmp_path / "figures" / "a.png").exists()  # the old run's
    status = output_status(tmp_path)
    assert status.state == "complete"
    assert set(status.manifest["files"]) == {"table.csv", "figures/b.png"}
    for bad in ("../x", "/etc/x", "a/../b", "a//b", ""):
        with pytest.raises(OutputError, match="not a file name"):
            _run(tmp_path / "other", {bad: b"x"})


def test_an_object_store_output_is_one_unit_too():
    """memory:// stands for any fsspec store: no rename, no flock."""
    import fsspec

    url = "memory://outputs-test/run"
    _run(url, {"a.txt": b"old a", "figures/f.png": b"F"})
    with pytest.raises(RuntimeError):
        _run(url, {"a.txt": b"new a"}, fail=True)
    fs = fsspec.filesystem("memory")
    assert fs.cat_file("/outputs-test/run/a.txt") == b"old a"
    assert output_status(url).state == "complete"
    # The lock is an object while held; a second writer is refused.
    with OutputDir(url, "first"):
        assert fs.isfile("/outputs-test/run/" + LOCK)
        with pytest.raises(OutputError, match=r"first \(PID"):
            _run(url, {})
    assert not fs.isfile("/outputs-test/run/" + LOCK)
    _run(url, {"b.txt": b"b"})
    assert output_status(url).manifest["files"].keys() == {"b.txt"}
    assert not fs.isfile("/outputs-test/run/a.txt")


@pytest.mark.parametrize(
    ("location", "match"),
    [
        ("nosuchscheme://bucket/x", "knows no nosuchscheme://"),
        ("s3:/bucket/x", "looks like a URL whose '//' was lost"),
        ("file://host/x", "names a local path"),
        ("abfs://container/x", "needs a package that is not installed"),
    ],
)
def test_a_location_that_is_no_directory_is_refused(
    tmp_path, monkeypatch, location, match
):
    from finite_time_ctrl.exceptions import SettingError

    monkeypatch.chdir(tmp_path)
    with pytest.raises(SettingError, match=match):
        OutputDir(location, "test")
    assert list(tmp_path.iterdir()) == []  # never a local folder
