"""Local worker processes: one one-thread batch per process, the default.

Processes, not threads of one batch: the OpenMP threads of one batch wait
for each other, and on a busy machine their throughput collapses, while
independent processes hold (docs/studies.md has the figures).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import signal

from ...simulate import usable_cores


def _ignore_sigint():
    """Leave Ctrl-C to the parent, which stops the pool (no tracebacks)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class ProcessExecutor:
    """``concurrent.futures`` worker processes with the spawn start method.

    Spawn, not fork: a forked child inherits the parent's OpenMP and
    Pinocchio state, and forking a threaded parent can deadlock.

    Args:
        max_workers: Number of processes; the usable cores by default.

    Raises:
        SettingError: If ``max_workers`` is not an integer >= 1.
    """

    def __init__(self, max_workers: int | None = None):
        """Check the count; the processes start on the first map."""
        from ...exceptions import SettingError

        if max_workers is None:
            max_workers = usable_cores()
        if (
            isinstance(max_workers, bool)
            or not isinstance(max_workers, int)
            or max_workers < 1
        ):
            raise SettingError(
                f"max_workers must be an integer >= 1; got {max_workers!r}"
            )
        self.workers = max_workers

    def map_unordered(self, fn, tasks):
        """Yield ``(index, result or exception)`` as chunks finish.

        Closing the generator (Ctrl-C in the caller) cancels the chunks
        not started and terminates the running ones.
        """
        tasks = list(tasks)
        pool = cf.ProcessPoolExecutor(
            max_workers=min(self.workers, max(1, len(tasks))),
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_ignore_sigint,
        )
        done = False
        try:
            futures = {pool.submit(fn, *t): i for i, t in enumerate(tasks)}
            for fut in cf.as_completed(futures):
                try:
                    result = fut.result()
                except Exception as err:  # a broken process: report it
                    result = err
                yield futures[fut], result
            done = True
        finally:
            if done:
                pool.shutdown(wait=True)
            else:
                _terminate(pool)

    def describe(self) -> dict:
        """Return what ran the study."""
        return {"executor": "processes", "workers": self.workers}

    def close(self) -> None:
        """Nothing to release: each map owns its pool."""


def _terminate(pool) -> None:
    """Stop a pool now: cancel what waits, kill what runs."""
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
        return
    # Before 3.14 there is no public way to stop running tasks: kill the
    # processes, then let shutdown reap them.
    for process in list(getattr(pool, "_processes", {}).values()):
        process.terminate()
    pool.shutdown(wait=True, cancel_futures=True)
