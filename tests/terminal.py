"""Run ``ftc`` with its stderr on a pseudo-terminal, as a user sees it."""

from __future__ import annotations

import fcntl
import os
import pty
import struct
import subprocess
import sys
import termios


def run_on_a_terminal(argv, *, cwd, env, timeout=120):
    """Return (exit status, what reached the terminal) of ``ftc argv``."""
    master, slave = pty.openpty()
    # A new pty is 0 columns wide, where tqdm draws nothing; a terminal
    # has a width.
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    proc = subprocess.Popen(
        [sys.executable, "-m", "finite_time_ctrl", *argv],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=slave,
    )
    os.close(slave)
    proc.communicate(timeout=timeout)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # the terminal closed with the process
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    return proc.returncode, b"".join(chunks).decode(errors="replace")
