"""Local worker processes: one one-thread batch per process, the default.

Processes, not threads of one batch: the OpenMP threads of one batch wait
for each other, and on a busy machine their throughput collapses, while
independent processes hold (docs/studies.md has the figures).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import threading
import weakref

from ...simulate import usable_cores

#: Seconds between a worker's checks that its parent is alive.
PARENT_POLL = 0.5


def _start_worker(slots: int, parent: int) -> None:
    """Set up a worker process of the pool.

    Ctrl-C is left to the parent, which stops the pool (no tracebacks);
    the chunk's engine threads are the cores over the pool's ``slots``
    (:mod:`~finite_time_ctrl.study._sizing`); and a watchdog thread ends
    the worker when its parent dies (``kill -9`` of ``ftc study`` must
    not leave workers computing for nobody, nor multiprocessing's
    resource tracker, which waits for them).
    """
    from .. import _sizing

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _sizing.SLOTS = slots
    threading.Thread(
        target=_exit_with_parent,
        args=(parent,),
        name="ftc-parent-watchdog",
        daemon=True,
    ).start()


def _exit_with_parent(parent: int) -> None:
    while os.getppid() == parent:
        threading.Event().wait(PARENT_POLL)
    os._exit(1)


class ProcessExecutor:
    """``concurrent.futures`` worker processes with the spawn start method.

    Spawn, not fork: a forked child inherits the parent's OpenMP and
    Pinocchio state, and forking a threaded parent can deadlock. The
    processes start on the first map and serve every later one until
    :meth:`close` (or until the executor is collected): a spawned worker
    imports the library and its dependencies, seconds on a busy machine,
    which ``ftc compare`` (one study per scenario) paid once per scenario
    while the engine ran each scenario's rollouts in a fraction of that.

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
        self._pool = None
        self._finalizer = None

    #: The workers are this machine's processes: they see its files.
    shares_files = True
    #: The pool has a fixed size.
    elastic = False

    def check_workers(self, versions: dict) -> dict:
        """Nothing to check: the workers run this interpreter."""
        return {}

    def map_unordered(self, fn, tasks):
        """Yield ``(index, result or exception)`` as chunks finish.

        Closing the generator (Ctrl-C in the caller) cancels the chunks
        not started and terminates the running ones (and the pool: the
        next map starts new processes).
        """
        tasks = list(tasks)
        pool = self._started()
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
            if not done:
                self._forget()
                _terminate(pool)

    def _started(self):
        """Return the pool, started if it is not."""
        pool = self._pool
        # A pool whose worker died (cf marks it broken) takes no work.
        if pool is not None and not getattr(pool, "_broken", False):
            return pool
        self._forget()
        pool = cf.ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_start_worker,
            initargs=(self.workers, os.getpid()),
        )
        self._pool = pool
        # Collected without close(): the processes are shut down then.
        self._finalizer = weakref.finalize(self, pool.shutdown, wait=False)
        return pool

    def _forget(self):
        """Drop the pool (its owner shuts it down or has terminated it)."""
        if self._finalizer is not None:
            self._finalizer.detach()
        self._pool = self._finalizer = None

    def describe(self) -> dict:
        """Return what ran the study."""
        return {"executor": "processes", "workers": self.workers}

    def close(self) -> None:
        """Shut the worker processes down (a later map starts others)."""
        pool = self._pool
        self._forget()
        if pool is not None:
            pool.shutdown(wait=True)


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
