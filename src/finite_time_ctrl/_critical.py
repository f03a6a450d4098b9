"""Steps an interrupt must not cut short, as the library declares them.

An output's publication (a few renames), or an import whose module
swallows interrupts (yourdfpy's trimesh catches ``BaseException`` in its
optional imports and is left half-built), is run inside :func:`critical`.
The library installs no signal handler of its own: the command line's
handlers (``finite_time_ctrl.cli._signals``) see that a critical step is
running and deliver the interrupt when it is done. Python code elsewhere
(a user's script under Python's default Ctrl-C handler) is interrupted
where it stands, as any Python code is.
"""

from __future__ import annotations

import contextlib
import threading

_depth = [0]
#: What to do once the outermost critical step is done (main thread).
_pending: list = []


@contextlib.contextmanager
def critical():
    """Mark the block as one that an interrupt must not cut short.

    Only the main thread is marked: Python runs signal handlers there
    alone. Nested blocks are one step; the interrupts noted meanwhile are
    delivered when the outermost one ends.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _depth[0] += 1
    try:
        yield
    finally:
        _depth[0] -= 1
        if _depth[0] == 0 and _pending:
            callbacks = list(_pending)
            _pending.clear()
            for callback in callbacks:
                callback()


def active() -> bool:
    """Whether a critical step is running in the main thread."""
    return _depth[0] > 0


def after(callback) -> None:
    """Call ``callback()`` once the running critical step is done."""
    _pending.append(callback)


__all__ = ["active", "after", "critical"]
