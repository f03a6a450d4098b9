"""How many threads Pinocchio's batched calls use: one by default.

``simulate_batch(n_threads=...)`` sets the count for the duration of a
batch; the batched dynamics of :class:`~finite_time_ctrl.Robot`
(``rneaInParallel``, ``abaInParallel``) read it. One thread is the
default: on a busy machine the OpenMP threads of a two-thread batch wait
for each other and its throughput collapses, while one thread holds
(docs/performance.md).
"""

from __future__ import annotations

import contextlib
import contextvars

_N_THREADS = contextvars.ContextVar("finite_time_ctrl_n_threads", default=1)


def batch_threads() -> int:
    """Return the thread count of the batched Pinocchio calls now."""
    return _N_THREADS.get()


@contextlib.contextmanager
def using_threads(n: int):
    """Run the body with ``n`` threads for the batched Pinocchio calls."""
    token = _N_THREADS.set(n)
    try:
        yield
    finally:
        _N_THREADS.reset(token)
