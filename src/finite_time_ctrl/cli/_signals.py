"""Ctrl-C and SIGTERM in ``ftc``: the one place that handles signals.

While a subcommand runs, :func:`handled` installs the handlers of SIGINT
and SIGTERM (the library installs none of its own):

- SIGTERM raises :class:`Terminated`, a ``KeyboardInterrupt``: its default
  action would end the process at once, between any two writes; as an
  exception it unwinds like Ctrl-C, through the cleanup of the outputs.
- Either signal waits while the library runs a step that must not be cut
  short (:func:`finite_time_ctrl._critical.critical`: an output's
  publication, an import that would swallow it) and is raised when the
  step is done. The handlers are the process's, not a thread's: a signal
  the kernel delivers to another thread (numpy's BLAS workers) is handled
  by them too, which blocking it in one thread would not achieve.
- An interrupt raised while Python runs a finalizer is dropped by CPython
  ("Exception ignored"); it is kept and raised again 5 ms later by a
  SIGALRM handler, outside the finalizer.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading

from .. import _critical


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that outputs are left consistent."""


@contextlib.contextmanager
def handled():
    """Handle SIGINT and SIGTERM as the module docstring says, meanwhile.

    Only in the main thread (where Python runs signal handlers); the old
    handlers are restored on the way out.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {
        signal.SIGINT: signal.signal(signal.SIGINT, _interrupt),
        signal.SIGTERM: signal.signal(signal.SIGTERM, _terminate),
        signal.SIGALRM: signal.signal(signal.SIGALRM, _raise_dropped),
    }
    old_hook = sys.unraisablehook
    sys.unraisablehook = _redeliver_interrupts(old_hook)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        for signum, handler in old.items():
            signal.signal(signum, handler)
        sys.unraisablehook = old_hook
        _DROPPED.clear()


def _raise(exception_type):
    def handler(signum, frame):
        if _critical.active():
            # Noted once: raised when the critical step is done.
            _critical.after(lambda: _raise_now(exception_type))
            return
        _raise_now(exception_type)

    return handler


def _raise_now(exception_type):
    raise exception_type()


_interrupt = _raise(KeyboardInterrupt)
_terminate = _raise(Terminated)

#: Interrupts a finalizer dropped, raised again by the SIGALRM handler.
_DROPPED: list = []


def _raise_dropped(signum, frame):
    if _DROPPED:
        raise _DROPPED.pop()


def _redeliver_interrupts(hook):
    """Return an unraisable hook that raises a dropped interrupt again."""

    def unraisable(info):
        if isinstance(info.exc_value, KeyboardInterrupt):
            _DROPPED.append(info.exc_value)
            signal.setitimer(signal.ITIMER_REAL, 0.005)
            return
        hook(info)

    return unraisable


__all__ = ["Terminated", "handled"]
