"""SIGINT and SIGTERM at random moments of ``ftc paper`` and ``ftc track``.

Observed before: an empty ``metrics.json``, a
truncated ``rollout.npz`` and 0-byte PNGs after a signal. Each trial
signals a run into a directory that holds a complete output, at a seeded
random moment after the run took its lock; afterwards the directory is
the previous complete output, a new complete one, or marked partial, with
every listed file matching its checksum and nothing else of ours left.

``ftc paper`` runs the paper's 5 s horizon; the hidden ``--t-final``
option shortens it for these tests (docs/guarantees.md).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from finite_time_ctrl.outputs import LOCK, MANIFEST, output_status

#: Trials per command: each is one subprocess run of about 2-4 s.
TRIALS = 4
SEED = 10

COMMANDS = {
    # Figures are drawn so that signals also land while PNGs are written.
    "paper": ["paper", "--t-final", "0.3", "--dpi", "30"],
    "track": ["track", "paper_2dof", "--t-final", "1.5", "--dpi", "30"],
}
#: Upper end of the random delay after the lock appears [s]: about the
#: length of a run past its start-up on this machine, so some signals come
#: after the run ended (exit 0) and most during it.
SPAN = {"paper": 3.0, "track": 1.5}


def _start(argv, out):
    return subprocess.Popen(
        [sys.executable, "-m", "finite_time_ctrl", *argv, "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )


def _snapshot(directory):
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


@pytest.mark.parametrize("command", list(COMMANDS))
def test_a_signal_leaves_a_complete_or_a_marked_partial_output(
    command, tmp_path
):
    out = tmp_path / "out"
    first = _start(COMMANDS[command], out)
    assert first.wait(timeout=120) == 0, first.stderr.read()
    first.stderr.close()
    rng = np.random.default_rng(SEED)
    seen = set()
    for _ in range(TRIALS):
        before = _snapshot(out)
        sig = (signal.SIGINT, signal.SIGTERM)[int(rng.integers(2))]
        delay = float(rng.uniform(0.0, SPAN[command]))
        run = _start(COMMANDS[command], out)
        deadline = time.monotonic() + 60
        while not (out / LOCK).exists() and run.poll() is None:
            assert time.monotonic() < deadline
            time.sleep(0.005)
        time.sleep(delay)
        # Once the lock is gone the run has published and is exiting; a
        # signal then (from here or a user) meets Python's own handlers
        # at interpreter shutdown, after the outputs are final.
        if (out / LOCK).exists():
            run.send_signal(sig)
        _, err = run.communicate(timeout=120)
        assert run.returncode in (0, 128 + sig, -sig), err
        assert "Traceback" not in err and "internal error" not in err, err

        status = output_status(out)
        listed = set(status.manifest["files"]) if status.manifest else set()
        after = _snapshot(out)
        if after == before:
            seen.add(f"previous ({run.returncode})")
        else:
            assert status.state in ("complete", "partial"), status
            seen.add(f"{status.state} ({run.returncode})")
        assert status.problems == []
        # No lock, staging area or temporary file is left behind.
        assert set(after) == listed | {MANIFEST}, sorted(after)
    # Not a property of the code: says which outcomes the seed exercised.
    print(f"{command}: outcomes {sorted(seen)}")


def test_an_interrupt_dropped_by_a_finalizer_is_delivered_again():
    """CPython drops an exception a signal handler raises inside a
    finalizer (printing "Exception ignored ..."), as if no signal came:
    seen once in about thirty signalled runs, a weakref callback of the
    garbage collector. ftc raises it again, outside the finalizer."""
    from finite_time_ctrl.cli._signals import Terminated, handled

    class DiesInterrupted:
        def __del__(self):
            raise Terminated()  # what the SIGTERM handler raises

    with pytest.raises(Terminated):
        with handled():
            doomed = DiesInterrupted()
            del doomed  # the finalizer runs here; its exception is dropped
            deadline = time.monotonic() + 2.0  # the alarm is due in 5 ms
            while time.monotonic() < deadline:
                pass
