"""Ctrl-C and SIGTERM held off over a step that must not be cut short.

Blocking the signals with ``pthread_sigmask`` is not enough: the mask is
the calling thread's, and the kernel delivers a signal sent to the
process to any thread that does not block it, such as numpy's BLAS
workers; CPython then runs the Python handler in the main thread at its
next bytecode, in the middle of the step. Here the handlers themselves
are replaced by ones that only note the signal; the old handlers are
restored at the end and each noted signal is raised again, so it acts
as it would have, after the step.
"""

from __future__ import annotations

import contextlib
import signal
import threading

#: The signals held: Ctrl-C and the polite kill.
HELD = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def interrupts_deferred():
    """Hold SIGINT and SIGTERM until the block is done, then deliver them.

    Python handlers run in the main thread only, so elsewhere a signal
    cannot interrupt the block and nothing is changed. A handler set from
    C (not visible to Python) is left as it is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    noted = []

    def note(signum, frame):
        if signum not in noted:
            noted.append(signum)

    previous = {}
    for sig in HELD:
        old = signal.getsignal(sig)
        if old is not None:
            previous[sig] = signal.signal(sig, note)
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        for sig in noted:
            signal.raise_signal(sig)


__all__ = ["HELD", "interrupts_deferred"]
