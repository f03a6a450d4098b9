"""Progress of long jobs: studies, ``ftc paper``, ``ftc compare``, design.

On a terminal, a tqdm bar on stderr (done, rate, ETA): tqdm handles
terminal widths, rates and ETAs well. Off a terminal (a log file, CI), a
bar's carriage returns make no sense, and a silent command looks hung
(``ftc compare`` printed nothing for 4.5 minutes): ``ftc`` prints one
plain line every :data:`INTERVAL` seconds instead, from a thread of its
own so that it comes even while one step takes long (:data:`LINES`); a
library call off a terminal stays silent. ``--quiet`` on the CLI:
nothing.
"""

from __future__ import annotations

import sys
import threading
import time

#: Seconds between two progress lines off a terminal.
INTERVAL = 5.0
#: Whether a job off a terminal prints those lines: the ``ftc`` command
#: sets it while it runs; a library call leaves it False (silent).
LINES = False


def progress_bar(total: int, *, desc: str, unit: str, show=None, done=0):
    """Return a bar with ``update(k)``, ``set_postfix_str(s)``, ``close()``.

    Args:
        total: How many units the job has.
        desc: What the bar counts for, e.g. ``"ftc paper"``.
        unit: One unit's name, e.g. ``"controller"``.
        show: ``None``: a bar on a terminal; elsewhere a line every
            :data:`INTERVAL` seconds if :data:`LINES`, else nothing; True:
            a bar; False: nothing.
        done: Units already done (a resumed job).
    """
    from tqdm import tqdm

    if show is None and not sys.stderr.isatty() and LINES:
        return ProgressLines(
            total, desc=desc, unit=unit, done=done, interval=INTERVAL
        )
    return tqdm(
        total=total,
        initial=done,
        unit=unit,
        desc=desc,
        disable=show is False or (show is None and not sys.stderr.isatty()),
        file=sys.stderr,
        smoothing=0.1,
        mininterval=0.5,
    )


class ProgressLines:
    """A line on stderr every ``interval`` seconds until :meth:`close`.

    ``ftc compare: 12/40 members (30 %) after 1 min 5 s, about 2 min 31 s
    left`` (the estimate from the mean rate so far, once a unit is done).

    Args:
        total: How many units the job has.
        desc: What is counted for.
        unit: One unit's name.
        done: Units already done.
        interval: Seconds between lines.
        file: Where the lines go (stderr when None).
    """

    def __init__(
        self,
        total: int,
        *,
        desc: str,
        unit: str,
        done: int = 0,
        interval: float = INTERVAL,
        file=None,
    ):
        """Start the clock and the thread that prints."""
        self.total, self.desc, self.unit = total, desc, unit
        self.n = self._start_n = done
        self.postfix = ""
        self._file = file
        self._start = time.monotonic()
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._thread = threading.Thread(
            target=self._run, args=(interval,), name="progress", daemon=True
        )
        self._thread.start()

    def update(self, k: int = 1) -> None:
        """Count ``k`` more units done."""
        with self._lock:
            self.n += k

    def set_postfix_str(self, text: str) -> None:
        """Say what is being done now (shown at the end of the line)."""
        with self._lock:
            self.postfix = str(text)

    def close(self) -> None:
        """Stop printing; safe to call twice."""
        self._stop.set()
        if self._thread is not threading.current_thread():
            self._thread.join()

    def line(self) -> str:
        """Return the line that would be printed now."""
        with self._lock:
            n, postfix = self.n, self.postfix
        elapsed = time.monotonic() - self._start
        pct = 100.0 * n / self.total if self.total else 100.0
        text = (
            f"{self.desc}: {n}/{self.total} {self.unit}s ({pct:.0f} %) "
            f"after {_duration(elapsed)}"
        )
        rate = (n - self._start_n) / elapsed if elapsed > 0 else 0.0
        if rate > 0 and n < self.total:
            text += f", about {_duration((self.total - n) / rate)} left"
        return f"{text}: {postfix}" if postfix else text

    def _run(self, interval: float) -> None:
        while not self._stop.wait(interval):
            print(self.line(), file=self._file or sys.stderr, flush=True)


def _duration(seconds: float) -> str:
    """Return a duration as ``"1 h 2 min"``, ``"3 min 4 s"`` or ``"5 s"``."""
    s = int(round(seconds))
    if s >= 3600:
        return f"{s // 3600} h {s % 3600 // 60} min"
    if s >= 60:
        return f"{s // 60} min {s % 60} s"
    return f"{s} s"
