"""A Dask cluster: ``dask.distributed.Client`` or a scheduler address.

What a chunk ships is the study (plain data and the robot's load recipe,
a ``functools.partial`` of :func:`~finite_time_ctrl.load_robot`) and its
member rows; each worker rebuilds the robot once per thread. Results, a
small DataFrame per chunk, come back to the client, which writes them.
"""

from __future__ import annotations


class DaskExecutor:
    """Chunks as Dask tasks, one per chunk, gathered as they finish.

    A worker lost mid-chunk is Dask's to handle: the scheduler reruns the
    chunk elsewhere (up to its ``allowed-failures``, then the chunk's
    members are rows with status -2, and ``resume`` runs them again).

    Args:
        client: A ``dask.distributed.Client``, or a scheduler address
            (``"tcp://host:8786"``) to connect to.

    Raises:
        ImportError: If ``distributed`` is not installed (the message says
            how to install it).
    """

    def __init__(self, client):
        """Connect (for an address) and count the worker threads."""
        try:
            from distributed import Client
        except ImportError as err:  # pragma: no cover - a test dependency
            raise ImportError(
                "the Dask executor needs distributed: pip install "
                '"finite_time_ctrl[cluster]"'
            ) from err
        self._owned = isinstance(client, str)
        self.client = Client(client) if self._owned else client

    @property
    def workers(self) -> int:
        """Worker threads of the cluster now (at least one)."""
        info = self.client.scheduler_info()
        return max(
            1, sum(w.get("nthreads", 1) for w in info["workers"].values())
        )

    def map_unordered(self, fn, tasks):
        """Yield ``(index, result or exception)`` as chunks finish."""
        from distributed import as_completed

        futures = {}
        for i, task in enumerate(tasks):
            fut = self.client.submit(fn, *task, pure=False)
            futures[fut.key] = (i, fut)
        try:
            for fut in as_completed([f for _, f in futures.values()]):
                i = futures[fut.key][0]
                try:
                    result = fut.result()
                except Exception as err:  # e.g. KilledWorker
                    result = err
                yield i, result
        finally:
            for _, fut in futures.values():
                fut.cancel()

    def describe(self) -> dict:
        """Return what ran the study."""
        return {
            "executor": "dask",
            "scheduler": self.client.scheduler.address,
            "workers": self.workers,
        }

    def close(self) -> None:
        """Close the client if this executor opened it."""
        if self._owned:
            self.client.close()
