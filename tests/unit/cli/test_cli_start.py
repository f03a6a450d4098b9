"""The first instructions of ``ftc``: Ctrl-C, closed pipes, missing extras.

Observed: Ctrl-C in the first 0.7 s of any command (Pinocchio's and
NumPy's imports) printed a full KeyboardInterrupt traceback;
``ftc compare --list-scenarios | head -1`` ended in "error: [Errno 32]
Broken pipe", exit 2; ``--plant mujoco`` without MuJoCo was reported as an
internal error of the library.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from finite_time_ctrl.cli import main

#: Delays after ftc's first instruction at which Ctrl-C is sent [s]: the
#: whole start-up (imports, argument parsing) whatever the machine's
#: speed, since a later signal lands in the rollout, which handles it too.
DELAYS = (0.0, 0.02, 0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8)

#: What the ``ftc`` script pip writes does, saying when main() starts.
_SCRIPT = """\
import os, sys
from finite_time_ctrl.cli import main
os.write(int(sys.argv[1]), b"x")
sys.exit(main(sys.argv[2:]))
"""


def _env():
    return {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}


def test_the_entry_point_imports_nothing_heavy():
    """Before main() runs no handler of ftc's can act: keep that short.

    The ``ftc`` script imports ``finite_time_ctrl.cli`` and calls its
    ``main``, which handles Ctrl-C from then on. That import took 0.75 s
    (NumPy, Pinocchio, every subcommand); now it is a few standard
    modules.
    """
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; import finite_time_ctrl.cli; "
            "print(' '.join(sorted(sys.modules)))",
        ],
        capture_output=True,
        text=True,
        env=_env(),
        timeout=120,
        check=True,
    )
    loaded = set(done.stdout.split())
    heavy = {
        "numpy",
        "pinocchio",
        "finite_time_ctrl.robot",
        "finite_time_ctrl.cli.track",
    }
    assert not loaded & heavy, sorted(loaded & heavy)


@pytest.mark.parametrize("delay", DELAYS)
def test_ctrl_c_during_start_up_is_one_line(delay, tmp_path):
    reader, writer = os.pipe()
    argv = ["track", "paper_2dof", "--t-final", "30", "--no-figures"]
    proc = subprocess.Popen(
        [
            sys.executable,
            "-c",
            _SCRIPT,
            str(writer),
            *argv,
            "--out",
            str(tmp_path / "out"),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=_env(),
        pass_fds=(writer,),
    )
    os.close(writer)
    assert os.read(reader, 1) == b"x"  # ftc's first instruction ran
    os.close(reader)
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert "Traceback" not in err, err
    assert proc.returncode == 130, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "interrupted" in lines[0], err


def test_a_closed_pipe_ends_quietly():
    reader, writer = os.pipe()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "finite_time_ctrl",
            "compare",
            "--list-scenarios",
        ],
        stdout=writer,
        stderr=subprocess.PIPE,
        text=True,
        env=_env(),
    )
    os.close(writer)
    os.close(reader)  # the reader went away (`| head -0`)
    _, err = proc.communicate(timeout=120)
    assert err == ""
    assert proc.returncode in (128 + signal.SIGPIPE, 0)


def test_a_missing_optional_package_is_one_line_with_the_fix(
    monkeypatch, capsys, tmp_path
):
    # What Python does when a module is missing: None in sys.modules
    # makes its import raise ModuleNotFoundError.
    monkeypatch.setitem(sys.modules, "mujoco", None)
    code = main(
        [
            "track",
            "paper_2dof",
            "--plant",
            "mujoco",
            "--t-final",
            "0.01",
            "--no-figures",
            "--out",
            str(tmp_path / "out"),
        ]
    )
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1
    assert "internal error" not in err
    assert 'pip install "finite_time_ctrl[mujoco]"' in err
